"""The quadcopter's physics step compiled by numba (a dependency; the pure-Python step is
the fallback where it is missing).

The kernel is the same generated source as the pure-Python `step_lag` (plants/copter/model.py),
compiled by numba without fast-math, so it does the same IEEE operations in the same order:
at load it is checked bit for bit against the Python step on a set of states, and refused
(with a warning) if any result differs. Importing numba takes a second or more, so nothing
here is imported at start-up: the CLI swaps the compiled step in after the first
HEARTBEAT when the run is unpaced or falls behind a fast pace (`Quadcopter.use_compiled_step`,
runner.COMPILE_MIN_SPEEDUP and BEHIND_SIM_S), MAVSITL_JIT=1 compiles it whenever a Quadcopter is built,
MAVSITL_JIT=0 never. The source is written once to a cache folder (MAVSITL_JIT_DIR,
default ~/.cache/mavsitl/jit) so numba's cache=True can keep the machine code.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import random
import sys

CONSTANTS = (
    "kf",
    "m",
    "g",
    "kdrag",
    "ixx",
    "iyy",
    "izz",
    "c",
    "fric",
    "kyz",
    "kzx",
    "kxy",
    "km",
    "ry1",
    "ry2",
    "ry3",
    "ry4",
    "rx1",
    "rx2",
    "rx3",
    "rx4",
    "rz1",
    "rz2",
    "rz3",
    "rz4",
)


_LOADED: dict = {}


def forced() -> bool:
    """MAVSITL_JIT=1: every Quadcopter compiles its step when it is built."""
    return os.environ.get("MAVSITL_JIT", "") not in ("", "0")


def allowed() -> bool:
    """Unless MAVSITL_JIT=0, `Quadcopter.use_compiled_step()` may swap the compiled step in
    (the CLI's warm-up thread does, after the first HEARTBEAT)."""
    return os.environ.get("MAVSITL_JIT", "") != "0"


def kernel_source(src: str) -> str:
    """The numba module made from the Python `step_lag` source `src`:
    `step_lag(k, x, c1..c4, lh, l1, un, ue, ud, dt)` -> 17-tuple, with the constants in the
    tuple k (CONSTANTS order) and without the rotor clamp (the caller's)."""
    head, body = src.split("\n", 1)
    assert head == "def step_lag(x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt):"
    body = body.replace("    out = [", "    out = (").replace("e1, e2, e3, e4]", "e1, e2, e3, e4)")
    body = body[: body.index("    if out[2] >= 0.0:")] + "    return out\n"
    return (
        "from math import sqrt\n\nfrom numba import njit\n\n\n@njit(cache=True)\n"
        "def step_lag(k, x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt):\n"
        f"    {', '.join(CONSTANTS)} = k\n" + body
    )


def load(ns: dict, python_step, python_source: str, quiet: bool = False):
    """The compiled step bound to the constants in `ns`, or None (numba missing, or the
    check against `python_step`, whose source is `python_source`, failed). `quiet`: no
    warning when numba is missing."""
    try:
        import numba  # noqa: F401
    except ImportError:
        if not quiet:
            print("warning: MAVSITL_JIT=1 but numba is not installed; pure-Python physics", file=sys.stderr)
        return None
    src = kernel_source(python_source)
    folder = os.environ.get("MAVSITL_JIT_DIR") or os.path.join(os.path.expanduser("~"), ".cache", "mavsitl", "jit")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"copter_step_{hashlib.sha256(src.encode()).hexdigest()[:16]}.py")
    if not os.path.exists(path):
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w") as fh:
            fh.write(src)
        os.replace(tmp, path)
    fn = _LOADED.get(path)
    if fn is None:
        if folder not in sys.path:  # numba's cache re-imports the module by name
            sys.path.append(folder)
        mod = importlib.import_module(os.path.basename(path)[:-3])
        fn = _LOADED[path] = mod.step_lag
    k = tuple(float(ns[n]) for n in CONSTANTS)

    def compiled_step(x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt):
        """The Python step_lag's result: the kernel's state, then its rotor clamp in flight."""
        out = list(fn(k, tuple(x), c1, c2, c3, c4, lh, l1, un, ue, ud, dt))
        if out[2] < 0.0 and (out[13] < 0.0 or out[14] < 0.0 or out[15] < 0.0 or out[16] < 0.0):
            for i in range(13, 17):
                if out[i] < 0.0:
                    out[i] = 0.0
        return out

    step = compiled_step

    rng = random.Random(1)
    for _ in range(200):  # bit-for-bit against the Python step, else refuse
        x = [rng.uniform(-3.0, 3.0) for _ in range(17)]
        x[2] = -abs(x[2]) - 0.5
        x[13:17] = [rng.uniform(0.0, 2600.0) for _ in range(4)]
        args = [rng.uniform(0.0, 2600.0) for _ in range(4)] + [0.98, 0.96, 1.0, -0.5, 0.2, 1 / 1200]
        want = python_step(list(x), *args)
        if step(list(x), *args) != want:
            print("warning: the compiled physics step differs from the Python one; not used", file=sys.stderr)
            return None
    return step
