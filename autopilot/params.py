"""Parameter tables in the AP_Param spirit: declared once per component, validated on set,
indexed in declaration order (the stable MAVLink param_index), saved atomically."""

from __future__ import annotations

import bisect
import math
import os
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from formats.paramfile import iter_pairs

MAX_NAME_LEN = 16  # MAVLink param_id


class ParamError(ValueError):
    """A parameter name or value was refused; the message says what is allowed."""


@dataclass(frozen=True)
class ParamSpec:
    """One declared parameter: name (<= 16 characters), default, allowed range, units, doc."""

    name: str
    default: float
    min: float
    max: float
    units: str = ""
    doc: str = ""
    integer: bool = False

    def __post_init__(self) -> None:
        if not 0 < len(self.name) <= MAX_NAME_LEN:
            raise ParamError(f"parameter name {self.name!r} must be 1..{MAX_NAME_LEN} characters")
        if not self.min <= self.default <= self.max:
            raise ParamError(f"{self.name}: default {self.default} outside [{self.min}, {self.max}]")


def int_spec(name: str, default: int, lo: int, hi: int, doc: str) -> ParamSpec:
    """An integer parameter without units (an option, a flag or a count)."""
    return ParamSpec(name, default, lo, hi, "", doc, integer=True)


def pid_specs(
    prefix: str,
    p: float,
    i: float,
    d: float,
    imax: float,
    *,
    ff: float = 0.0,
    fltt: float = 0.0,
    flte: float = 0.0,
    fltd: float = 0.0,
    p_max: float = 100.0,
    imax_max: float = 100.0,
    units: str = "",
) -> list[ParamSpec]:
    """The AC_PID parameter block (P, I, D, FF, IMAX, FLTT, FLTE, FLTD) for one loop."""
    return [
        ParamSpec(prefix + "P", p, 0.0, p_max, units, "proportional gain"),
        ParamSpec(prefix + "I", i, 0.0, p_max, units, "integral gain (per second)"),
        ParamSpec(prefix + "D", d, 0.0, p_max, units, "derivative gain (seconds)"),
        ParamSpec(prefix + "FF", ff, 0.0, p_max, units, "feed-forward gain on the target"),
        ParamSpec(prefix + "IMAX", imax, 0.0, imax_max, "", "integrator limit"),
        ParamSpec(prefix + "FLTT", fltt, 0.0, 200.0, "Hz", "target filter, 0 off"),
        ParamSpec(prefix + "FLTE", flte, 0.0, 200.0, "Hz", "error filter, 0 off"),
        ParamSpec(prefix + "FLTD", fltd, 0.0, 200.0, "Hz", "derivative filter, 0 off"),
    ]


Listener = Callable[[str, float], None]


def _temp_prefix(path: str) -> str:
    return f".{os.path.basename(path)}.tmp-"


def clean_stale_temp_files(path: str) -> list[str]:
    """Delete the temp files a `save(path)` killed mid-write (kill -9) left beside `path`.
    Call at start, before anything saves to it; returns what was removed."""
    folder = os.path.dirname(os.path.abspath(path))
    prefix, removed = _temp_prefix(path), []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        if name.startswith(prefix):
            try:
                os.unlink(os.path.join(folder, name))
                removed.append(name)
            except OSError:
                pass
    return removed


class ParamStore:
    """Values for a fixed list of specs. `set` refuses unknown names, NaN and out-of-range
    values with a ParamError and leaves the old value in place."""

    def __init__(self, specs: Iterable[ParamSpec]) -> None:
        self._specs: dict[str, ParamSpec] = {}
        for s in specs:
            if s.name in self._specs:
                raise ParamError(f"parameter {s.name} declared twice")
            self._specs[s.name] = s
        self._names = list(self._specs)
        self._sorted = sorted(self._names)  # group() finds a prefix's names by bisection
        self._order = {n: i for i, n in enumerate(self._names)}
        self._values = {n: float(s.default) for n, s in self._specs.items()}
        self._listeners: list[tuple[str, Listener]] = []
        self.save_path: str | None = None

    # -- reading ---------------------------------------------------------------------------
    def __getitem__(self, name: str) -> float:
        return self._values[name]

    def __contains__(self, name: object) -> bool:
        return name in self._values

    def __len__(self) -> int:
        return len(self._names)

    def get(self, name: str, default: float | None = None) -> float | None:
        """The value, or `default` for a name this store does not declare."""
        return self._values.get(name, default)

    def spec(self, name: str) -> ParamSpec:
        """The declaration of `name`; ParamError if unknown."""
        try:
            return self._specs[name]
        except KeyError:
            raise ParamError(f"unknown parameter {name!r}") from None

    def index(self, name: str) -> int:
        """The MAVLink param_index of `name` (its declaration order); ParamError if unknown."""
        self.spec(name)
        return self._names.index(name)

    def name_at(self, index: int) -> str:
        """The name at MAVLink param_index `index`; ParamError outside the table."""
        if not 0 <= index < len(self._names):
            raise ParamError(f"parameter index {index} outside 0..{len(self._names) - 1}")
        return self._names[index]

    def names(self) -> list[str]:
        return list(self._names)

    def group(self, prefix: str) -> dict[str, float]:
        """Values whose names start with `prefix`, keyed by the rest of the name, in
        declaration order."""
        if not prefix:
            return dict(self._values)
        names, i = self._sorted, bisect.bisect_left(self._sorted, prefix)
        j = i
        while j < len(names) and names[j].startswith(prefix):
            j += 1
        found = names[i:j]
        if len(found) > 1:
            found.sort(key=self._order.__getitem__)
        k = len(prefix)
        return {n[k:]: self._values[n] for n in found}

    # -- writing ---------------------------------------------------------------------------
    def subscribe(self, prefix: str, fn: Listener) -> None:
        """Call fn(name, value) after every accepted change of a name starting with prefix."""
        self._listeners.append((prefix, fn))

    def set(self, name: str, value: float, *, save: bool = True) -> float:
        """Validate and store; returns the stored value. Raises ParamError on refusal."""
        spec = self.spec(name)
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ParamError(f"{name}: value {value!r} is not a number") from None
        if not math.isfinite(v):
            raise ParamError(f"{name}: value must be finite, got {v}")
        if spec.integer:
            v = float(round(v))
        if not spec.min <= v <= spec.max:
            raise ParamError(f"{name}: {v:g} outside [{spec.min:g}, {spec.max:g}] {spec.units}".rstrip())
        if v == self._values[name]:
            return v
        old = self._values[name]
        self._values[name] = v
        try:
            for prefix, fn in self._listeners:
                if name.startswith(prefix):
                    fn(name, v)
        except ParamError:
            self._values[name] = old
            for prefix, fn in self._listeners:
                if name.startswith(prefix):
                    fn(name, old)
            raise
        if save and self.save_path:
            self.save(self.save_path)
        return v

    def load_file(self, path: str) -> int:
        """Apply `NAME VALUE` (or `NAME,VALUE`) lines; '#' starts a comment. Returns the count."""
        n = 0
        try:
            with open(path, encoding="utf-8") as fh:
                lines = fh.readlines()
        except UnicodeDecodeError as exc:
            raise ParamError(f"{path}: not UTF-8 text (byte {exc.start}); want 'NAME VALUE' lines") from None
        for lineno, name, value in iter_pairs(lines, path=path, error=ParamError):
            try:
                self.set(name, float(value), save=False)
            except (ParamError, ValueError) as exc:
                raise ParamError(f"{path}:{lineno}: {exc}") from None
            n += 1
        return n

    def save(self, path: str) -> None:
        """Write every value atomically: temp file in the same folder, fsync, rename."""
        folder = os.path.dirname(os.path.abspath(path))
        try:
            mode = os.stat(path).st_mode & 0o777
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path), dir=folder)
        try:
            os.fchmod(fd, mode)  # mkstemp makes 0600; keep the file's usual permissions
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                for name in self._names:
                    fh.write(f"{name} {self._values[name]:.9g}\n")
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
