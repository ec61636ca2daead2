"""altitude-ramp: climb or descend at a fixed rate in GUIDED (a Blimp's LOITER), paced by vehicle time."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from gcs_tools.connect import Message, VehicleLink, mavlink
from gcs_tools.errors import FlightError, GcsError
from gcs_tools.guided import arm_when_ready, on_ground, set_mode, takeoff, wait_altitude

Output = Callable[[str], None] | None

RAMP_TAKEOFF_ALT_M = 3.0
MIN_TAKEOFF_ALT_M = 1.0
SETPOINT_PERIOD_S = 0.1  # vehicle seconds (10 Hz of vehicle time)
DEFAULT_TOLERANCE_M = 0.5
FRAMES = ("global", "local")

# Use x/y/z position and vz velocity; ignore vx/vy, accelerations, yaw, yaw rate.
TYPE_MASK = (
    mavlink.POSITION_TARGET_TYPEMASK_VX_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_VY_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_AX_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_AY_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_AZ_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
)


@dataclass(frozen=True)
class Ramp:
    """Altitude target (m above home) as a function of vehicle time (s)."""

    start_alt: float
    to_alt: float
    rate: float
    t0: float

    @property
    def direction(self) -> float:
        return 1.0 if self.to_alt >= self.start_alt else -1.0

    @property
    def duration(self) -> float:
        return abs(self.to_alt - self.start_alt) / self.rate

    def target(self, t: float) -> float:
        elapsed = min(max(0.0, t - self.t0), self.duration)
        return self.start_alt + self.direction * self.rate * elapsed

    def climb_rate(self, t: float) -> float:
        """Commanded vertical speed, up positive (0 once the ramp is done)."""
        return self.direction * self.rate if t - self.t0 < self.duration else 0.0


@dataclass
class RampResult:
    final_alt_m: float
    target_alt_m: float
    ramp_vehicle_s: float
    setpoints_sent: int


def ramp_takeoff_alt(to_alt: float) -> float:
    """Takeoff altitude when starting on the ground: --to if small, else 3 m."""
    if to_alt < MIN_TAKEOFF_ALT_M:
        raise GcsError(f"--to {to_alt:g} m is below {MIN_TAKEOFF_ALT_M:g} m; cannot start a ramp from the ground")
    return min(to_alt, RAMP_TAKEOFF_ALT_M)


class _Setpoints:
    """Sends position+vz targets in the chosen frame, holding x/y fixed."""

    def __init__(self, link: VehicleLink, frame: str, gpi: Message, local: Message | None):
        self.link = link
        self.frame = frame
        self.lat = gpi.lat
        self.lon = gpi.lon
        self.alt0 = gpi.relative_alt / 1000.0
        self.local = local
        self.sent = 0

    def send(self, t: float, alt: float, climb: float) -> None:
        link = self.link
        time_boot_ms = int(round(t * 1000)) & 0xFFFFFFFF
        # velocity north/east/down, acceleration x/y/z, yaw, yaw rate: only the climb is used
        rest = (0.0, 0.0, -climb, 0.0, 0.0, 0.0, 0.0, 0.0)
        if self.frame == "global":
            link.mav.set_position_target_global_int_send(
                time_boot_ms,
                link.target_system,
                link.target_component,
                mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                TYPE_MASK,
                self.lat,
                self.lon,
                alt,
                *rest,
            )
        else:
            z = self.local.z - (alt - self.alt0)
            link.mav.set_position_target_local_ned_send(
                time_boot_ms,
                link.target_system,
                link.target_component,
                mavlink.MAV_FRAME_LOCAL_NED,
                TYPE_MASK,
                self.local.x,
                self.local.y,
                z,
                *rest,
            )
        self.sent += 1


def _latest(link: VehicleLink, mtype: str, timeout: float = 5.0) -> Message:
    msg = link.recv(mtype, timeout=timeout)
    if msg is None:
        raise GcsError(f"vehicle sends no {mtype} (requested streams not honoured?)")
    return msg


def altitude_ramp(
    link: VehicleLink,
    to_alt: float,
    rate: float,
    *,
    hold: float = 2.0,
    tolerance: float = DEFAULT_TOLERANCE_M,
    frame: str = "global",
    out: Output = None,
) -> RampResult:
    """Ramp the altitude target to ``to_alt`` m (above home) at ``rate`` m/s.

    Arms and takes off first if disarmed. The target moves with the vehicle's
    time_boot_ms and setpoints go out every 0.1 vehicle second. Returns once
    within ``tolerance`` of ``to_alt`` for ``hold`` vehicle seconds.
    """
    if not (rate > 0 and math.isfinite(rate)):
        raise ValueError(f"--rate must be a positive number, got {rate}")
    if hold < 0:
        raise ValueError(f"--hold must not be negative, got {hold}")
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")

    def say(text: str) -> None:
        if out is not None:
            out(text)

    def on_text(msg: Message) -> None:
        if msg.get_type() == "STATUSTEXT":
            say(f"vehicle: {msg.text}")

    link.add_hook(on_text)
    try:
        intervals = {
            mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 10.0,
            mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 2.0,
            mavlink.MAVLINK_MSG_ID_SYSTEM_TIME: 2.0,
        }
        if frame == "local":
            intervals[mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED] = 10.0
        link.request_streams(intervals=intervals)
        _latest(link, "GLOBAL_POSITION_INT")

        guided = link.guided_mode  # GUIDED, or LOITER on a Blimp
        if link.is_copter and (not link.armed or on_ground(link)):
            start = ramp_takeoff_alt(to_alt)
            if not link.armed:
                say(f"arming in {guided}")
                arm_when_ready(link, out=say)
            elif link.custom_mode != link.mode_number(guided):
                set_mode(link, link.mode_number(guided), guided)
            takeoff(link, start, out=say)
            wait_altitude(link, 0.9 * start)
        elif not link.armed:  # airships and planes fly from where they are
            say(f"arming in {guided}")
            arm_when_ready(link, out=say)
        elif link.custom_mode != link.mode_number(guided):
            set_mode(link, link.mode_number(guided), guided)

        gpi = _latest(link, "GLOBAL_POSITION_INT")
        local = _latest(link, "LOCAL_POSITION_NED") if frame == "local" else None
        ramp = Ramp(gpi.relative_alt / 1000.0, float(to_alt), float(rate), gpi.time_boot_ms / 1000.0)
        setpoints = _Setpoints(link, frame, gpi, local)
        say(f"ramp {ramp.start_alt:.2f} m -> {ramp.to_alt:.2f} m at {rate:g} m/s ({ramp.duration:.1f} vehicle s)")
        setpoints.send(ramp.t0, ramp.target(ramp.t0), ramp.climb_rate(ramp.t0))
        next_send = ramp.t0 + SETPOINT_PERIOD_S
        say(f"t=   0.0 s  alt {ramp.start_alt:7.2f} m  target {ramp.start_alt:7.2f} m  err  +0.00 m")
        next_print = 1.0  # ramp-relative vehicle seconds
        in_band_since: float | None = None
        alt = ramp.start_alt
        while True:
            msg = link.recv(("GLOBAL_POSITION_INT", "HEARTBEAT"), timeout=0.01)
            if not link.armed:
                raise FlightError("vehicle disarmed during the altitude ramp")
            now = link.vehicle_time_s()
            if now is not None and now >= next_send:
                # Catch up on whole periods only; never send bursts after a stall.
                periods = math.floor((now - next_send) / SETPOINT_PERIOD_S)
                t_send = next_send + periods * SETPOINT_PERIOD_S
                setpoints.send(t_send, ramp.target(t_send), ramp.climb_rate(t_send))
                next_send = t_send + SETPOINT_PERIOD_S
            if msg is None or msg.get_type() != "GLOBAL_POSITION_INT":
                continue
            t = msg.time_boot_ms / 1000.0
            alt = msg.relative_alt / 1000.0
            if t - ramp.t0 >= next_print:
                say(
                    f"t={t - ramp.t0:6.1f} s  alt {alt:7.2f} m  target {ramp.target(t):7.2f} m  "
                    f"err {alt - ramp.target(t):+6.2f} m"
                )
                next_print = math.floor(t - ramp.t0) + 1.0
            if abs(alt - ramp.to_alt) <= tolerance:
                if in_band_since is None:
                    in_band_since = t
                if t - in_band_since >= hold:
                    say(f"holding {alt:.2f} m within {tolerance:g} m of {ramp.to_alt:g} m for {hold:g} s")
                    return RampResult(
                        final_alt_m=alt,
                        target_alt_m=ramp.to_alt,
                        ramp_vehicle_s=t - ramp.t0,
                        setpoints_sent=setpoints.sent,
                    )
            else:
                in_band_since = None
    finally:
        link.remove_hook(on_text)
