"""An on-disk memo for a design that is slow and a pure function of its inputs.

scipy's robust pole placement (Yang-Tits) is an iteration in Python: about half a second for
DORA's 9-state, 3-output observer, plus about as much to import scipy.signal, and DORA flies
that gain from its first tick. Its result depends only on the matrices, the poles and the
scipy that computed it, so, as numba's `cache=True` keeps compiled code, the gain is kept
under a key made of exactly those (SHA-256 of the float64 bytes and shapes, and scipy's
version): a later run with the same inputs reads the same bits instead of recomputing them.
The caller checks what it reads (lti.place recomputes a gain that does not place its poles).

The directory is $MAVSITL_CACHE_DIR, else $XDG_CACHE_HOME/mavsitl, else ~/.cache/mavsitl;
MAVSITL_CACHE_DIR set to an empty string turns the memo off. Entries are written to a temporary
file and renamed, so concurrent runs (pytest-xdist) never see half a file; a directory that
cannot be written only means the design is computed every time."""

from __future__ import annotations

import hashlib
import os
import tempfile

import numpy as np

ENV = "MAVSITL_CACHE_DIR"


def cache_dir() -> str | None:
    """Where entries live, or None if the memo is off."""
    d = os.environ.get(ENV)
    if d is not None:
        return d or None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "mavsitl")


def key(kind: str, version: str, *arrays: np.ndarray) -> str:
    """A name for the entry: the kind, the computing library's version and every input."""
    h = hashlib.sha256(f"{kind}|{version}".encode())
    for a in arrays:
        h.update(repr((a.dtype.str, a.shape)).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return f"{kind}-{h.hexdigest()[:40]}.npy"


def load(name: str, shape: tuple[int, ...]) -> np.ndarray | None:
    """The stored float64 array of that shape, or None (no entry, memo off, unreadable)."""
    d = cache_dir()
    if d is None:
        return None
    try:
        a = np.load(os.path.join(d, name), allow_pickle=False)
    except (OSError, ValueError):
        return None
    if a.shape != shape or a.dtype != np.float64:
        return None
    return a


def store(name: str, a: np.ndarray) -> None:
    """Keep `a` under `name` (atomically); a directory that cannot be written is skipped."""
    d = cache_dir()
    if d is None:
        return
    try:
        os.makedirs(d, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.save(f, np.asarray(a, dtype=np.float64), allow_pickle=False)
            os.replace(tmp, os.path.join(d, name))
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        return  # a read-only or full disk: the design is simply recomputed next time
