"""monitor: one status line per wall second, STATUSTEXTs as they arrive."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping

from gcs_tools.connect import Message, VehicleLink, enum_name, mavlink, mode_name

Output = Callable[[str], None]

_FIX_NAMES = {
    0: "no GPS",
    1: "no fix",
    2: "2D",
    3: "3D",
    4: "DGPS",
    5: "RTK float",
    6: "RTK fixed",
    7: "static",
    8: "PPP",
}


def _one_decimal(value: float) -> str:
    return f"{round(value, 1) + 0.0:.1f}"  # + 0.0 turns -0.0 into 0.0


def status_line(last: Mapping[str, Message]) -> str:
    """One status line from the latest message of each type (missing parts show '-')."""
    hb = last.get("HEARTBEAT")
    gpi = last.get("GLOBAL_POSITION_INT")
    hud = last.get("VFR_HUD")
    gps = last.get("GPS_RAW_INT")
    sys_status = last.get("SYS_STATUS")
    current = last.get("MISSION_CURRENT")

    mode = mode_name(hb) if hb else "-"
    if hb is None:
        armed = "-"
    elif hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED:
        armed = "ARMED"
    else:
        armed = "DISARMED"
    alt = f"{_one_decimal(gpi.relative_alt / 1000.0)}m" if gpi else "-"
    if hud is not None:
        speed = f"{_one_decimal(hud.groundspeed)}m/s"
        heading = f"{hud.heading:d}"
    elif gpi is not None:
        speed = f"{math.hypot(gpi.vx, gpi.vy) / 100.0:.1f}m/s"
        heading = f"{gpi.hdg // 100:d}" if gpi.hdg != 65535 else "-"
    else:
        speed = heading = "-"
    if gps is not None:
        gps_text = f"{_FIX_NAMES.get(gps.fix_type, str(gps.fix_type))}/{gps.satellites_visible}sats"
    else:
        gps_text = "-"
    if sys_status is not None and sys_status.voltage_battery != 65535:
        battery = f"{sys_status.voltage_battery / 1000.0:.2f}V"
        if sys_status.battery_remaining >= 0:
            battery += f" {sys_status.battery_remaining}%"
    else:
        battery = "-"
    seq = str(current.seq) if current is not None else "-"
    return f"{mode} {armed} alt {alt} gs {speed} hdg {heading} gps {gps_text} batt {battery} wp {seq}"


def statustext_line(msg: Message) -> str:
    severity = enum_name("MAV_SEVERITY", msg.severity).replace("MAV_SEVERITY_", "")
    return f"STATUSTEXT {severity}: {msg.text}"


def run_monitor(
    link: VehicleLink,
    out: Output,
    *,
    count: int | None = None,
    duration: float | None = None,
    period: float = 1.0,
) -> int:
    """Print status lines every ``period`` wall s until ``count`` lines or ``duration`` s.

    With neither it runs until the link deadline, a lost link or Ctrl-C
    (exceptions). Returns the number of status lines printed.
    """
    if count is not None and count < 1:
        raise ValueError(f"--count must be at least 1, got {count}")
    end = None if duration is None else time.monotonic() + duration

    def on_text(msg: Message) -> None:
        if msg.get_type() == "STATUSTEXT":
            out(statustext_line(msg))

    link.add_hook(on_text)
    lines = 0
    try:
        link.request_streams()
        next_line = time.monotonic()
        while count is None or lines < count:
            now = time.monotonic()
            if end is not None and now >= end:
                break
            if now >= next_line:
                out(status_line(link.last))
                lines += 1
                next_line += period
                if next_line < now:
                    next_line = now + period
                continue
            wake = next_line if end is None else min(next_line, end)
            link.recv(timeout=wake - now)
    finally:
        link.remove_hook(on_text)
    return lines
