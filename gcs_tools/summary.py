"""summary: what a recorded flight did, from its tlog.

Vehicle figures (modes, arming, mission, altitude, speed, distance, STATUSTEXT)
use only the vehicle's messages (the system sending a HEARTBEAT with autopilot !=
INVALID); message counts cover every message in the log. Times are seconds from
the first record.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field

from pymavlink import mavextra

from gcs_tools.tlog import (
    MAV_MODE_FLAG_SAFETY_ARMED,
    PathLike,
    Tlog,
    VehicleInfo,
    is_vehicle_heartbeat,
    load_tlog,
)

TOP_TYPES = 15


def haversine_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Great-circle distance in metres between two points given in degrees (pymavlink's
    mavextra.distance_lat_lon: haversine on the mean Earth radius, 6371 km)."""
    return mavextra.distance_lat_lon(lat1, lon1, lat2, lon2)


@dataclass
class ModeSpan:
    """One stretch in a flight mode: from ``start_s`` for ``duration_s`` seconds."""

    name: str
    start_s: float
    duration_s: float


@dataclass
class FlightSummary:
    """Figures of one tlog (see :func:`summarize`)."""

    path: str
    start_us: int
    end_us: int
    messages: int
    bad_bytes: int
    vehicle: VehicleInfo | None
    other_systems: dict[int, int] = field(default_factory=dict)  # sysid -> HEARTBEAT type
    modes: list[ModeSpan] = field(default_factory=list)
    arming: list[tuple[float, bool]] = field(default_factory=list)  # (t, armed)
    reached: list[tuple[float, int]] = field(default_factory=list)  # (t, seq)
    max_rel_alt_m: float | None = None
    alt_source: str = ""
    max_groundspeed_mps: float | None = None
    speed_source: str = ""
    distance_m: float | None = None
    statustexts: list[tuple[float, int, str]] = field(default_factory=list)  # (t, severity, text)
    counts: Counter = field(default_factory=Counter)

    @property
    def duration_s(self) -> float:
        return (self.end_us - self.start_us) * 1e-6

    def mode_totals(self) -> dict[str, float]:
        """Seconds in each mode, in order of first use."""
        totals: dict[str, float] = {}
        for span in self.modes:
            totals[span.name] = totals.get(span.name, 0.0) + span.duration_s
        return totals

    def rate_hz(self, mtype: str) -> float:
        """Average rate of ``mtype`` over the log (0 for a log of a single instant)."""
        return self.counts[mtype] / self.duration_s if self.duration_s > 0 else 0.0


def summarize(log: PathLike | Tlog) -> FlightSummary:
    """Summarise a tlog given as a path or an already loaded :class:`Tlog`."""
    from pymavlink import mavutil

    tlog = log if isinstance(log, Tlog) else load_tlog(log)
    records = tlog.records
    start_us = records[0].timestamp_us
    vehicle = tlog.vehicle()
    summary = FlightSummary(
        path=tlog.path,
        start_us=start_us,
        end_us=records[-1].timestamp_us,
        messages=len(records),
        bad_bytes=tlog.bad_bytes,
        vehicle=vehicle,
        counts=Counter(r.msg.get_type() for r in records),
    )

    def t_of(timestamp_us: int) -> float:
        return (timestamp_us - start_us) * 1e-6

    mode_name: str | None = None
    mode_start = 0.0
    armed: bool | None = None
    last_fix: tuple[float, float] | None = None
    distance = 0.0
    max_gpi_alt = max_hud_alt = max_hud_speed = max_gpi_speed = None
    for ts, msg in records:
        mtype = msg.get_type()
        sysid = msg.get_srcSystem()
        if mtype == "HEARTBEAT" and (vehicle is None or sysid != vehicle.sysid):
            summary.other_systems.setdefault(sysid, msg.type)
        if vehicle is None or sysid != vehicle.sysid:
            continue
        t = t_of(ts)
        if mtype == "HEARTBEAT":
            if not is_vehicle_heartbeat(msg) or msg.get_srcComponent() != vehicle.compid:
                continue
            name = mavutil.mode_string_v10(msg)
            if name != mode_name:
                if mode_name is not None:
                    summary.modes.append(ModeSpan(mode_name, mode_start, t - mode_start))
                mode_name, mode_start = name, t
            now_armed = bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
            if armed is not None and now_armed != armed or armed is None and now_armed:
                summary.arming.append((t, now_armed))
            armed = now_armed
        elif mtype == "MISSION_ITEM_REACHED":
            summary.reached.append((t, msg.seq))
        elif mtype == "STATUSTEXT":
            text = msg.text.decode("utf-8", "replace") if isinstance(msg.text, bytes) else msg.text
            summary.statustexts.append((t, msg.severity, text))
        elif mtype == "GLOBAL_POSITION_INT":
            alt = msg.relative_alt / 1000.0
            max_gpi_alt = alt if max_gpi_alt is None else max(max_gpi_alt, alt)
            speed = math.hypot(msg.vx, msg.vy) / 100.0
            max_gpi_speed = speed if max_gpi_speed is None else max(max_gpi_speed, speed)
            if msg.lat != 0 or msg.lon != 0:
                fix = (msg.lat * 1e-7, msg.lon * 1e-7)
                if last_fix is not None:
                    distance += haversine_m(*last_fix, *fix)
                last_fix = fix
        elif mtype == "VFR_HUD":
            max_hud_alt = msg.alt if max_hud_alt is None else max(max_hud_alt, msg.alt)
            speed = msg.groundspeed
            max_hud_speed = speed if max_hud_speed is None else max(max_hud_speed, speed)
    if mode_name is not None:
        summary.modes.append(ModeSpan(mode_name, mode_start, t_of(summary.end_us) - mode_start))
    if max_gpi_alt is not None:
        summary.max_rel_alt_m, summary.alt_source = max_gpi_alt, "GLOBAL_POSITION_INT.relative_alt"
    elif max_hud_alt is not None:
        summary.max_rel_alt_m, summary.alt_source = float(max_hud_alt), "VFR_HUD.alt"
    if max_hud_speed is not None:
        summary.max_groundspeed_mps, summary.speed_source = float(max_hud_speed), "VFR_HUD.groundspeed"
    elif max_gpi_speed is not None:
        summary.max_groundspeed_mps, summary.speed_source = max_gpi_speed, "GLOBAL_POSITION_INT vx, vy"
    if last_fix is not None:
        summary.distance_m = distance
    return summary


def _enum_name(enum: str, value: int, prefix: str) -> str:
    from pymavlink.dialects.v20 import ardupilotmega

    entry = ardupilotmega.enums.get(enum, {}).get(value)
    if entry is None or entry.name.endswith("_ENUM_END"):
        return str(value)
    name = entry.name
    return name[len(prefix) :] if name.startswith(prefix) else name


def _utc(timestamp_us: int) -> str:
    return time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(timestamp_us / 1e6))


def _figure(label: str, value: float | None, fmt: str, source: str, missing: str) -> str:
    """'label: value unit (source)', with fmt as 'SPEC UNIT' (e.g. '.2f m'); 'label: n/a (missing)'
    when there is no value."""
    if value is None:
        return f"{label}: n/a ({missing})"
    spec, unit = fmt.split(" ", 1)
    return f"{label}: {value:{spec}} {unit} ({source})"


def format_summary(s: FlightSummary, *, max_statustexts: int = 10) -> str:
    """The summary as the text ``python -m gcs_tools summary`` prints."""
    lines = [
        f"file: {s.path}",
        f"duration: {s.duration_s:.2f} s ({_utc(s.start_us)} to {_utc(s.end_us)} UTC)",
        f"messages: {s.messages} ({len(s.counts)} types), bad data skipped: {s.bad_bytes} bytes",
    ]
    if s.vehicle is None:
        lines.append("vehicle: none found (no HEARTBEAT with autopilot other than INVALID)")
    else:
        v = s.vehicle
        lines.append(
            f"vehicle: sysid {v.sysid} compid {v.compid}, "
            f"type {v.type} ({_enum_name('MAV_TYPE', v.type, 'MAV_TYPE_')}), "
            f"autopilot {v.autopilot} ({_enum_name('MAV_AUTOPILOT', v.autopilot, 'MAV_AUTOPILOT_')})"
        )
    if s.other_systems:
        others = ", ".join(
            f"{sysid} ({_enum_name('MAV_TYPE', kind, 'MAV_TYPE_')})" for sysid, kind in sorted(s.other_systems.items())
        )
        lines.append(f"other systems: {others}")
    if s.modes:
        lines.append("modes: " + ", ".join(f"{n} {d:.1f} s" for n, d in s.mode_totals().items()))
        for span in s.modes:
            lines.append(f"  t={span.start_s:8.2f} s  {span.name} for {span.duration_s:.2f} s")
    else:
        lines.append("modes: none (no vehicle HEARTBEAT)")
    if s.arming:
        lines.append(
            "arming: " + ", ".join(f"{'armed' if armed else 'disarmed'} at t={t:.2f} s" for t, armed in s.arming)
        )
    else:
        lines.append("arming: never armed")
    if s.reached:
        lines.append("mission items reached: " + ", ".join(f"{seq} at t={t:.2f} s" for t, seq in s.reached))
    else:
        lines.append("mission items reached: none")
    gpi = "GLOBAL_POSITION_INT"
    lines += [
        _figure("max relative altitude", s.max_rel_alt_m, ".2f m", s.alt_source, f"no {gpi} or VFR_HUD"),
        _figure("max ground speed", s.max_groundspeed_mps, ".2f m/s", s.speed_source, f"no VFR_HUD or {gpi}"),
        _figure("distance flown", s.distance_m, ".1f m", gpi, f"no {gpi} with a position"),
    ]
    lines.append(f"STATUSTEXT: {len(s.statustexts)}")
    for t, severity, text in s.statustexts[:max_statustexts]:
        lines.append(f"  t={t:8.2f} s  [{_enum_name('MAV_SEVERITY', severity, 'MAV_SEVERITY_')}] {text}")
    if len(s.statustexts) > max_statustexts:
        lines.append(f"  ... {len(s.statustexts) - max_statustexts} more")
    ranked = sorted(s.counts.items(), key=lambda kv: (-kv[1], kv[0]))
    lines.append(f"messages by type (top {min(TOP_TYPES, len(ranked))} of {len(ranked)}):")
    width = max((len(name) for name, _ in ranked[:TOP_TYPES]), default=4)
    for name, count in ranked[:TOP_TYPES]:
        lines.append(f"  {name:<{width}} {count:6d} {s.rate_hz(name):7.2f}/s")
    return "\n".join(lines)
