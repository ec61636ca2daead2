"""compare: check a recorded flight (run) against a reference flight, field by field.

Only the vehicle's messages are used (the system whose HEARTBEAT has autopilot !=
INVALID). Both logs get a time axis in seconds from an alignment point: the first
vehicle message (``time``), the first arming (``arm``: a vehicle HEARTBEAT gaining
MAV_MODE_FLAG_SAFETY_ARMED) or the first MISSION_ITEM_REACHED (``first-reached``).
``each-reached`` starts as ``first-reached`` and re-aligns the run at every later
MISSION_ITEM_REACHED that matches the reference's (same seq, same order): each leg of a
mission is compared from its own start, so a leg reached a telemetry period late does not
shift every leg after it.
The run is linearly interpolated at the reference's sample times where the two
overlap, and each field passes if no absolute deviation exceeds its tolerance. With a time
tolerance of T seconds the deviation at a reference sample is the smallest over run times
within +-T of it (a tube: the run may lead or lag the reference by up to T).

Fields are ``MESSAGE.field`` names of the ardupilotmega dialect, in the units
below (raw units otherwise), plus ``mission_events``: the sequence of
MISSION_ITEM_REACHED seqs, which must match exactly. GLOBAL_POSITION_INT.lat/.lon
are metres north/east of the reference's first position fix (samples without a fix,
lat = lon = 0, are ignored); angles marked wrap-aware compare modulo a full turn.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from formats.paramfile import iter_pairs
from gcs_tools.errors import GcsError
from gcs_tools.tlog import (
    MAV_MODE_FLAG_SAFETY_ARMED,
    PathLike,
    Tlog,
    TlogError,
    TlogFormatError,
    VehicleInfo,
    is_vehicle_heartbeat,
    load_tlog,
)

MISSION_EVENTS = "mission_events"
ALIGNMENTS = ("time", "arm", "first-reached", "each-reached")
EARTH_RADIUS_M = 6371000.0  # pymavlink's mean radius (mavextra.distance_lat_lon), as summary uses
# Note in the report when the run covers less of the reference than this at either end.
COVERAGE_NOTE_S = 0.5

DEFAULT_TOLERANCES: dict[str, float] = {
    "GLOBAL_POSITION_INT.lat": 2.0,
    "GLOBAL_POSITION_INT.lon": 2.0,
    "GLOBAL_POSITION_INT.relative_alt": 1.0,
    "ATTITUDE.roll": 0.1,
    "ATTITUDE.pitch": 0.1,
    "ATTITUDE.yaw": 0.2,
    "VFR_HUD.groundspeed": 1.0,
    MISSION_EVENTS: 0.0,
}
DEFAULT_FIELDS: tuple[str, ...] = tuple(DEFAULT_TOLERANCES)

_TWO_PI = 2 * math.pi
# (message, field) -> (kind, scale, unit, wrap period or None, invalid raw value or None)
_KNOWN: dict[tuple[str, str], tuple[str, float, str, float | None, int | None]] = {
    ("GLOBAL_POSITION_INT", "lat"): ("north", 1e-7, "m north", None, None),
    ("GLOBAL_POSITION_INT", "lon"): ("east", 1e-7, "m east", None, None),
    ("GLOBAL_POSITION_INT", "relative_alt"): ("value", 1e-3, "m", None, None),
    ("GLOBAL_POSITION_INT", "alt"): ("value", 1e-3, "m", None, None),
    ("GLOBAL_POSITION_INT", "vx"): ("value", 1e-2, "m/s", None, None),
    ("GLOBAL_POSITION_INT", "vy"): ("value", 1e-2, "m/s", None, None),
    ("GLOBAL_POSITION_INT", "vz"): ("value", 1e-2, "m/s", None, None),
    ("GLOBAL_POSITION_INT", "hdg"): ("value", 1e-2, "deg", 360.0, 65535),
    ("ATTITUDE", "roll"): ("value", 1.0, "rad", _TWO_PI, None),
    ("ATTITUDE", "pitch"): ("value", 1.0, "rad", None, None),
    ("ATTITUDE", "yaw"): ("value", 1.0, "rad", _TWO_PI, None),
    ("ATTITUDE", "rollspeed"): ("value", 1.0, "rad/s", None, None),
    ("ATTITUDE", "pitchspeed"): ("value", 1.0, "rad/s", None, None),
    ("ATTITUDE", "yawspeed"): ("value", 1.0, "rad/s", None, None),
    ("VFR_HUD", "groundspeed"): ("value", 1.0, "m/s", None, None),
    ("VFR_HUD", "airspeed"): ("value", 1.0, "m/s", None, None),
    ("VFR_HUD", "climb"): ("value", 1.0, "m/s", None, None),
    ("VFR_HUD", "alt"): ("value", 1.0, "m", None, None),
    ("VFR_HUD", "heading"): ("value", 1.0, "deg", 360.0, None),
}


class ToleranceError(GcsError, ValueError):
    """A field name, tolerance or tolerance file is invalid."""


class AlignmentError(TlogError, ValueError):
    """A log lacks the event the comparison is aligned on."""


# -- fields ----------------------------------------------------------------------------


@dataclass(frozen=True)
class FieldSpec:
    """How one field is extracted: ``kind`` is value, north, east or events."""

    name: str
    msg_type: str
    attr: str
    kind: str
    scale: float = 1.0
    unit: str = ""
    wrap: float | None = None
    invalid: int | None = None


_MESSAGE_FIELDS: dict[str, list[str]] | None = None


def _message_fields() -> dict[str, list[str]]:
    global _MESSAGE_FIELDS
    if _MESSAGE_FIELDS is None:
        from pymavlink.dialects.v20 import ardupilotmega

        _MESSAGE_FIELDS = {cls.msgname: list(cls.fieldnames) for cls in ardupilotmega.mavlink_map.values()}
    return _MESSAGE_FIELDS


def field_spec(name: str) -> FieldSpec:
    """The spec of ``MESSAGE.field`` or ``mission_events``; ToleranceError if unknown."""
    if name == MISSION_EVENTS:
        return FieldSpec(name, "MISSION_ITEM_REACHED", "seq", "events", unit="seq")
    match = re.fullmatch(r"([A-Z0-9_]+)\.([a-z0-9_]+)", name)
    if not match:
        raise ToleranceError(f"invalid field {name!r}: expected MESSAGE.field (e.g. ATTITUDE.roll) or {MISSION_EVENTS}")
    msg_type, attr = match.groups()
    fields = _message_fields().get(msg_type)
    if fields is None:
        raise ToleranceError(f"invalid field {name!r}: no message {msg_type} in the ardupilotmega dialect")
    if attr not in fields:
        raise ToleranceError(f"invalid field {name!r}: {msg_type} has fields {', '.join(fields)}")
    known = _KNOWN.get((msg_type, attr))
    if known is None:
        return FieldSpec(name, msg_type, attr, "value")
    kind, scale, unit, wrap, invalid = known
    return FieldSpec(name, msg_type, attr, kind, scale, unit, wrap, invalid)


def _check_tolerance(name: str, value: Any) -> float:
    try:
        tol = float(value)
    except (TypeError, ValueError):
        raise ToleranceError(f"tolerance of {name} must be a number, got {value!r}") from None
    if not math.isfinite(tol) or tol < 0:
        raise ToleranceError(f"tolerance of {name} must be a finite number >= 0, got {value!r}")
    if name == MISSION_EVENTS and tol != 0:
        raise ToleranceError(f"{MISSION_EVENTS} must match exactly: its tolerance can only be 0, got {value!r}")
    return tol


def parse_tolerance(text: str) -> tuple[str, float]:
    """``FIELD=VALUE`` (as given to --tol) as (field, tolerance)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name or not value.strip():
        raise ToleranceError(f"invalid tolerance {text!r}: expected FIELD=VALUE, e.g. ATTITUDE.roll=0.2")
    field_spec(name)
    return name, _check_tolerance(name, value.strip())


def load_tolerance_file(path: PathLike) -> dict[str, float]:
    """Tolerances from a file of ``FIELD TOLERANCE`` lines (``FIELD = TOLERANCE`` also
    accepted); blank lines and text after ``#`` are ignored."""
    tolerances: dict[str, float] = {}
    with open(path, encoding="utf-8") as fh:
        pairs = iter_pairs(fh, path=path, separators="=", expected="FIELD TOLERANCE", error=ToleranceError)
        for lineno, name, value in pairs:
            try:
                field_spec(name)
                tolerances[name] = _check_tolerance(name, value)
            except ToleranceError as exc:
                raise ToleranceError(f"{path}:{lineno}: {exc}") from None
    return tolerances


def resolve_fields(
    fields: Sequence[str] | None, tolerances: Mapping[str, float] | None
) -> list[tuple[FieldSpec, float]]:
    """Fields to compare with their tolerances.

    Without ``fields``: DEFAULT_FIELDS plus any other field named in
    ``tolerances``. ``tolerances`` override DEFAULT_TOLERANCES; a field with neither
    is a ToleranceError, as is a tolerance for a field not in an explicit ``fields``.
    """
    tolerances = dict(tolerances or {})
    for name, value in tolerances.items():
        field_spec(name)
        tolerances[name] = _check_tolerance(name, value)
    if fields is None:
        names = list(DEFAULT_FIELDS) + [n for n in tolerances if n not in DEFAULT_TOLERANCES]
    else:
        names = list(dict.fromkeys(fields))
        if not names:
            raise ToleranceError("no fields to compare")
        extra = [n for n in tolerances if n not in names]
        if extra:
            raise ToleranceError(
                f"tolerance given for {', '.join(extra)}, not among the compared fields ({', '.join(names)})"
            )
    resolved = []
    for name in names:
        spec = field_spec(name)
        if name in tolerances:
            tol = tolerances[name]
        elif name in DEFAULT_TOLERANCES:
            tol = DEFAULT_TOLERANCES[name]
        else:
            raise ToleranceError(f"no tolerance for {name}: give one (e.g. --tol {name}=VALUE)")
        resolved.append((spec, tol))
    return resolved


# -- results ---------------------------------------------------------------------------


def _all_within(count: int) -> str:
    return "the field is within tolerance" if count == 1 else f"all {count} fields within tolerance"


def _decimals(tolerance: float) -> int:
    if tolerance == 0 or tolerance >= 0.01:
        return 2
    return min(6, int(math.ceil(-math.log10(tolerance))) + 1)


@dataclass
class FieldResult:
    """Outcome for one field; times are seconds from the alignment point.

    ``max_dev``/``rms_dev`` are None when nothing could be compared; for
    mission_events ``max_dev`` is the number of mismatched positions.
    ``first_fail_value``/``first_fail_reference`` are the run and reference
    values at ``first_fail_s``.
    """

    name: str
    max_dev: float | None
    rms_dev: float | None
    tolerance: float
    first_fail_s: float | None
    passed: bool
    unit: str = ""
    samples: int = 0
    first_fail_value: Any = None
    first_fail_reference: Any = None
    note: str = ""
    ref_series: Any = field(default=None, repr=False, compare=False)
    run_series: Any = field(default=None, repr=False, compare=False)

    def failure_message(self) -> str:
        """'FIELD at t=T s: value V, reference R, tolerance TOL' (empty if passed)."""
        if self.passed:
            return ""
        if self.first_fail_s is None:
            return f"{self.name}: {self.note}"
        d = _decimals(self.tolerance)

        def show(x: Any) -> str:
            if x is None:
                return "none"
            if isinstance(x, int):
                return str(x)
            return f"{x:.{d}f}"

        text = (
            f"{self.name} at t={self.first_fail_s:.2f} s: value {show(self.first_fail_value)}, "
            f"reference {show(self.first_fail_reference)}, tolerance {self.tolerance:.{d}f}"
        )
        return f"{text} ({self.note})" if self.note and self.name == MISSION_EVENTS else text


@dataclass
class ComparisonResult:
    """Per-field results of :func:`compare_tlogs`.

    ``run_t0_s``/``ref_t0_s``: where the alignment point lies, in seconds from the
    first record of each log.
    """

    run_path: str
    ref_path: str
    align: str
    run_vehicle: VehicleInfo
    ref_vehicle: VehicleInfo
    run_t0_s: float
    ref_t0_s: float
    fields: list[FieldResult]

    @property
    def passed(self) -> bool:
        return all(f.passed for f in self.fields)

    @property
    def failed(self) -> list[FieldResult]:
        return [f for f in self.fields if not f.passed]

    def field(self, name: str) -> FieldResult:
        for result in self.fields:
            if result.name == name:
                return result
        raise KeyError(f"{name} was not compared (fields: {', '.join(f.name for f in self.fields)})")

    def failure_message(self) -> str:
        """One line per failed field, earliest failure first."""
        failed = sorted(
            self.failed,
            key=lambda f: (f.first_fail_s is None, f.first_fail_s if f.first_fail_s is not None else 0.0),
        )
        if not failed:
            return _all_within(len(self.fields))
        return "\n".join(f.failure_message() for f in failed)

    def summary_line(self) -> str:
        failed = self.failed
        if not failed:
            return f"PASSED: {_all_within(len(self.fields))}"
        return f"FAILED: {len(failed)} of {len(self.fields)} fields out of tolerance: " + ", ".join(
            f.name for f in failed
        )

    def format_report(self) -> str:
        """The table, failures and summary line that ``compare`` prints."""
        lines = [
            f"run:       {self.run_path} (vehicle sysid {self.run_vehicle.sysid}, "
            f"t=0 at {self.run_t0_s:.2f} s into the log)",
            f"reference: {self.ref_path} (vehicle sysid {self.ref_vehicle.sysid}, "
            f"t=0 at {self.ref_t0_s:.2f} s into the log)",
            f"aligned by: {self.align}",
        ]
        width = max([len("FIELD")] + [len(f.name) for f in self.fields])
        lines.append(
            f"{'FIELD':<{width}}  {'UNIT':<8} {'MAX DEV':>9} {'RMS DEV':>9} {'TOL':>8} "
            f"{'FIRST FAIL':>10} {'SAMPLES':>7}  RESULT"
        )
        for f in self.fields:
            d = _decimals(f.tolerance)
            max_dev = (
                "-" if f.max_dev is None else (f"{f.max_dev:.0f}" if f.name == MISSION_EVENTS else f"{f.max_dev:.{d}f}")
            )
            rms_dev = "-" if f.rms_dev is None else f"{f.rms_dev:.{d}f}"
            first = "-" if f.first_fail_s is None else f"{f.first_fail_s:.2f} s"
            verdict = "ok" if f.passed else "FAIL"
            lines.append(
                f"{f.name:<{width}}  {f.unit:<8} {max_dev:>9} {rms_dev:>9} {f.tolerance:>8.{d}f} "
                f"{first:>10} {f.samples:>7}  {verdict}" + (f"  ({f.note})" if f.note else "")
            )
        if not self.passed:
            lines.extend(f"  {line}" for line in self.failure_message().splitlines())
        lines.append(self.summary_line())
        return "\n".join(lines)


# -- extraction ------------------------------------------------------------------------


def _vehicle_of(tlog: Tlog) -> VehicleInfo:
    vehicle = tlog.vehicle()
    if vehicle is None:
        raise TlogFormatError(f"{tlog.path}: no vehicle in the log (no HEARTBEAT with autopilot other than INVALID)")
    return vehicle


def _alignment_us(tlog: Tlog, vehicle: VehicleInfo, records: list, align: str) -> int:
    if align == "time":
        return records[0].timestamp_us
    if align == "arm":
        armed: bool | None = None
        started_armed = False
        for ts, msg in records:
            if not is_vehicle_heartbeat(msg):
                continue
            now_armed = bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
            if armed is None:
                started_armed = now_armed
            elif now_armed and not armed:
                return ts
            armed = now_armed
        extra = " (it is armed from its first HEARTBEAT)" if started_armed else ""
        raise AlignmentError(
            f"{tlog.path}: cannot align by arm: no vehicle HEARTBEAT gaining "
            f"MAV_MODE_FLAG_SAFETY_ARMED{extra}; try --align time"
        )
    if align in ("first-reached", "each-reached"):
        for ts, msg in records:
            if msg.get_type() == "MISSION_ITEM_REACHED":
                return ts
        raise AlignmentError(
            f"{tlog.path}: cannot align by {align}: no MISSION_ITEM_REACHED from the vehicle; try --align time or arm"
        )
    raise ValueError(f"unknown alignment {align!r}: expected one of {', '.join(ALIGNMENTS)}")


class _Flight:
    """The vehicle's messages of one log, grouped by type, on the aligned time axis."""

    def __init__(self, tlog: Tlog, align: str):
        self.tlog = tlog
        self.vehicle = _vehicle_of(tlog)
        records = tlog.from_system(self.vehicle.sysid)
        self.t0_us = _alignment_us(tlog, self.vehicle, records, align)
        self.t0_in_log_s = (self.t0_us - tlog.start_us) * 1e-6
        self.by_type: dict[str, list[tuple[float, Any]]] = {}
        for ts, msg in records:
            self.by_type.setdefault(msg.get_type(), []).append(((ts - self.t0_us) * 1e-6, msg))

    def first_fix(self) -> tuple[float, float] | None:
        for _t, msg in self.by_type.get("GLOBAL_POSITION_INT", ()):
            if msg.lat != 0 or msg.lon != 0:
                return msg.lat * 1e-7, msg.lon * 1e-7
        return None

    def series(self, spec: FieldSpec, origin: tuple[float, float] | None):
        """(times, values) numpy arrays of ``spec``, sorted by time."""
        import numpy as np

        times: list[float] = []
        values: list[float] = []
        for t, msg in self.by_type.get(spec.msg_type, ()):
            if spec.kind in ("north", "east"):
                if (msg.lat == 0 and msg.lon == 0) or origin is None:
                    continue
                if spec.kind == "north":
                    value = math.radians(msg.lat * 1e-7 - origin[0]) * EARTH_RADIUS_M
                else:
                    dlon = (msg.lon * 1e-7 - origin[1] + 180.0) % 360.0 - 180.0
                    value = math.radians(dlon) * EARTH_RADIUS_M * math.cos(math.radians(origin[0]))
            else:
                raw = getattr(msg, spec.attr)
                if not isinstance(raw, (int, float)) or isinstance(raw, bool):
                    raise ToleranceError(f"{spec.name} is not a number (it is {type(raw).__name__})")
                if spec.invalid is not None and raw == spec.invalid:
                    continue
                value = raw * spec.scale
            times.append(t)
            values.append(value)
        t_arr = np.asarray(times, dtype=float)
        v_arr = np.asarray(values, dtype=float)
        order = np.argsort(t_arr, kind="stable")
        return t_arr[order], v_arr[order]

    def events(self) -> list[tuple[float, int]]:
        return [(t, msg.seq) for t, msg in self.by_type.get("MISSION_ITEM_REACHED", ())]

    def realign_on(self, reference: _Flight) -> None:
        """Shift each stretch of this flight that starts at a MISSION_ITEM_REACHED so that the
        event falls where the reference's same event does (events compared in order; from the
        first that differs in seq on, the last common shift holds)."""
        import bisect

        anchors: list[tuple[float, float]] = []  # (this flight's event time, shift)
        for (t_self, seq_self), (t_ref, seq_ref) in zip(self.events(), reference.events()):
            if seq_self != seq_ref:
                break
            anchors.append((t_self, t_ref - t_self))
        if not anchors:
            return
        starts = [t for t, _shift in anchors]
        for msg_type, records in self.by_type.items():
            shifted = []
            for t, msg in records:
                i = bisect.bisect_right(starts, t) - 1
                shifted.append((t + anchors[i][1] if i >= 0 else t, msg))
            self.by_type[msg_type] = shifted


def _exceeds(absdev, tol: float):
    return absdev > tol * (1 + 1e-9) + 1e-12  # no failure from float rounding at the limit


TIME_TOL_STEPS = 10  # shifts tried on each side of a sample within the time tolerance


def _shifted_deviation(spec: FieldSpec, t, reference, run_t, run_v, time_tol_s: float):
    """(value, deviation) of the run at each reference time, with the run shifted by the
    shift in [-time_tol_s, +time_tol_s] (in TIME_TOL_STEPS steps a side) that deviates least;
    only shifts that stay within the run count (shift 0 always does: see the caller's mask)."""
    import numpy as np

    series = np.unwrap(run_v, period=spec.wrap) if spec.wrap else run_v
    best_value = best_dev = None
    for shift in np.linspace(-time_tol_s, time_tol_s, 2 * TIME_TOL_STEPS + 1) if time_tol_s > 0 else (0.0,):
        value = np.interp(t + shift, run_t, series)
        if spec.wrap:
            half = spec.wrap / 2
            dev = (value - reference + half) % spec.wrap - half
        else:
            dev = value - reference
        outside = (t + shift < run_t[0]) | (t + shift > run_t[-1])  # no run there to shift to
        dev = np.where(outside, np.inf, dev)
        if best_dev is None:
            best_value, best_dev = value, dev
        else:
            better = np.abs(dev) < np.abs(best_dev)
            best_value, best_dev = np.where(better, value, best_value), np.where(better, dev, best_dev)
    if spec.wrap:
        half = spec.wrap / 2
        best_value = (best_value + half) % spec.wrap - half if reference.min() < 0 else best_value % spec.wrap
    return best_value, best_dev


def _compare_series(
    spec: FieldSpec,
    tol: float,
    ref,
    run,
    start_s: float | None = None,
    time_tol_s: float = 0.0,
    end_s: float | None = None,
) -> FieldResult:
    import numpy as np

    ref_t, ref_v = ref
    run_t, run_v = run
    base = dict(name=spec.name, tolerance=tol, unit=spec.unit, ref_series=ref, run_series=run)
    if len(ref_t) == 0:
        return FieldResult(
            max_dev=None,
            rms_dev=None,
            first_fail_s=None,
            passed=True,
            note="no samples in the reference: not compared",
            **base,
        )
    if len(run_t) == 0:
        return FieldResult(
            max_dev=None, rms_dev=None, first_fail_s=None, passed=False, note="no samples in the run", **base
        )
    mask = (ref_t >= run_t[0]) & (ref_t <= run_t[-1])
    if start_s is not None:
        mask &= ref_t >= start_s
    if end_s is not None:
        mask &= ref_t <= end_s
    if not mask.any():
        return FieldResult(
            max_dev=None,
            rms_dev=None,
            first_fail_s=None,
            passed=False,
            note=f"the run's samples (t={run_t[0]:.2f}..{run_t[-1]:.2f} s) do not overlap the "
            f"reference's (t={ref_t[0]:.2f}..{ref_t[-1]:.2f} s)",
            **base,
        )
    t = ref_t[mask]
    reference = ref_v[mask]
    value, dev = _shifted_deviation(spec, t, reference, run_t, run_v, time_tol_s)
    absdev = np.abs(dev)
    bad = np.flatnonzero(_exceeds(absdev, tol))
    note = ""
    lo = ref_t[0] if start_s is None else max(ref_t[0], start_s)
    hi = ref_t[-1] if end_s is None else min(ref_t[-1], end_s)
    if lo < t[0] - COVERAGE_NOTE_S or hi > t[-1] + COVERAGE_NOTE_S:
        note = f"compared t={t[0]:.2f}..{t[-1]:.2f} s only, where the run has samples"
    first = int(bad[0]) if len(bad) else None
    return FieldResult(
        max_dev=float(absdev.max()),
        rms_dev=float(math.sqrt(float(np.mean(dev * dev)))),
        first_fail_s=float(t[first]) if first is not None else None,
        passed=first is None,
        samples=int(len(t)),
        first_fail_value=float(value[first]) if first is not None else None,
        first_fail_reference=float(reference[first]) if first is not None else None,
        note=note,
        **base,
    )


def _compare_events(spec: FieldSpec, ref: list[tuple[float, int]], run: list[tuple[float, int]]) -> FieldResult:
    import numpy as np

    ref_seqs = [seq for _t, seq in ref]
    run_seqs = [seq for _t, seq in run]
    length = max(len(ref_seqs), len(run_seqs))

    def at(seqs: list[int], i: int) -> int | None:
        return seqs[i] if i < len(seqs) else None

    mismatched = [i for i in range(length) if at(ref_seqs, i) != at(run_seqs, i)]
    note = f"run reached {run_seqs}, reference reached {ref_seqs}"
    ref_series = (np.array([t for t, _ in ref], dtype=float), np.array(ref_seqs, dtype=float))
    run_series = (np.array([t for t, _ in run], dtype=float), np.array(run_seqs, dtype=float))
    result = FieldResult(
        name=spec.name,
        max_dev=float(len(mismatched)),
        rms_dev=None,
        tolerance=0.0,
        first_fail_s=None,
        passed=not mismatched,
        unit=spec.unit,
        samples=len(ref_seqs),
        note=note,
        ref_series=ref_series,
        run_series=run_series,
    )
    if mismatched:
        i = mismatched[0]
        result.first_fail_s = ref[i][0] if i < len(ref) else run[i][0]
        result.first_fail_value = at(run_seqs, i)
        result.first_fail_reference = at(ref_seqs, i)
    return result


def compare_tlogs(
    run: PathLike | Tlog,
    ref: PathLike | Tlog,
    fields: Sequence[str] | None = None,
    tolerances: Mapping[str, float] | None = None,
    align: str = "time",
    start_s: float | None = None,
    time_tol_s: float = 0.0,
    end_s: float | None = None,
) -> ComparisonResult:
    """Compare the run's vehicle telemetry with the reference's (see the module doc).
    With ``start_s``, series are compared only from that aligned time on (e.g. 0: from the
    alignment event, when what comes before it is paced by a GCS's wall clock), and with
    ``end_s`` up to that aligned time (a stretch the events alone should judge); with
    ``time_tol_s``, the run may lead or lag the reference by up to that many seconds.

    ``run``/``ref`` are tlog paths or loaded :class:`~gcs_tools.tlog.Tlog` objects;
    ``fields`` default to DEFAULT_FIELDS, ``tolerances`` ({field: absolute
    tolerance}) override DEFAULT_TOLERANCES (see :func:`resolve_fields`).
    Raises OSError / TlogFormatError for unreadable logs, ToleranceError for bad
    fields or tolerances, AlignmentError if a log lacks the alignment event.
    """
    if align not in ALIGNMENTS:
        raise ValueError(f"unknown alignment {align!r}: expected one of {', '.join(ALIGNMENTS)}")
    if start_s is not None and end_s is not None and not end_s > start_s:
        raise ToleranceError(f"the comparison window is empty: from {start_s:g} s until {end_s:g} s")
    if not (math.isfinite(time_tol_s) and time_tol_s >= 0):
        raise ToleranceError(f"time tolerance must be a finite number of seconds >= 0, got {time_tol_s!r}")
    specs = resolve_fields(fields, tolerances)
    run_log = run if isinstance(run, Tlog) else load_tlog(run)
    ref_log = ref if isinstance(ref, Tlog) else load_tlog(ref)
    run_flight = _Flight(run_log, align)
    ref_flight = _Flight(ref_log, align)
    if align == "each-reached":
        run_flight.realign_on(ref_flight)
    origin = ref_flight.first_fix()
    results = []
    for spec, tol in specs:
        if spec.kind == "events":
            results.append(_compare_events(spec, ref_flight.events(), run_flight.events()))
        else:
            ref_series, run_series = ref_flight.series(spec, origin), run_flight.series(spec, origin)
            results.append(_compare_series(spec, tol, ref_series, run_series, start_s, time_tol_s, end_s))
    return ComparisonResult(
        run_path=run_log.path,
        ref_path=ref_log.path,
        align=align,
        run_vehicle=run_flight.vehicle,
        ref_vehicle=ref_flight.vehicle,
        run_t0_s=run_flight.t0_in_log_s,
        ref_t0_s=ref_flight.t0_in_log_s,
        fields=results,
    )


# -- plot ------------------------------------------------------------------------------


def plot_comparison(result: ComparisonResult, path: PathLike) -> None:
    """PNG with one subplot per field: run and reference against aligned time."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    count = len(result.fields)
    fig = Figure(figsize=(10, 2.2 * count + 0.8))
    FigureCanvasAgg(fig)
    axes = fig.subplots(count, 1, sharex=True, squeeze=False)[:, 0]
    for ax, f in zip(axes, result.fields):
        style = dict(drawstyle="steps-post", marker="o") if f.name == MISSION_EVENTS else {}
        for label, series, color, width in (
            ("reference", f.ref_series, "tab:blue", 2.4),
            ("run", f.run_series, "tab:orange", 1.2),
        ):
            if series is not None and len(series[0]):
                ax.plot(series[0], series[1], label=label, color=color, linewidth=width, **style)
        if f.first_fail_s is not None:
            ax.axvline(f.first_fail_s, color="tab:red", linestyle="--", linewidth=1, label="first fail")
        verdict = "ok" if f.passed else "FAIL"
        ax.set_title(f"{f.name} [{f.unit or 'raw'}] tol {f.tolerance:g}: {verdict}", fontsize=9, loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel(f"time from alignment ({result.align}) [s]")
    fig.suptitle(f"run {result.run_path} vs reference {result.ref_path}", fontsize=9)
    height = fig.get_figheight()
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.45 / height))  # room for the title
    fig.savefig(path, dpi=90)


def tolerances_from(items: Iterable[str]) -> dict[str, float]:
    """A dict from ``FIELD=VALUE`` strings (later ones win)."""
    return dict(parse_tolerance(item) for item in items)
