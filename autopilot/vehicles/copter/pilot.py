"""Pilot input of the quadcopter (ArduCopter's get_pilot_desired_*): RC sticks to lean angles,
yaw rate, climb rate, horizontal velocity and the throttle curve. Stale RC reads as centred
sticks and zero throttle."""

from __future__ import annotations

import math

CLIMB_DEADZONE = 0.1  # of the throttle stick's half travel


class PilotInput:
    def __init__(self, copter) -> None:
        self.c = copter

    def throttle_curve(self) -> float:
        """Throttle stick to throttle, with mid stick at MOT_THST_HOVER."""
        c = self.c
        x = min(max((c.rc[2] - 1000) / 1000.0, 0.0), 1.0) if c.rc_fresh() else 0.0
        h = c.params["MOT_THST_HOVER"]
        return 2 * x * h if x < 0.5 else h + (x - 0.5) * 2 * (1.0 - h)

    def climb_rate(self) -> float:
        """Throttle stick to climb rate (m/s, up positive) at PILOT_SPEED_UP / _DN."""
        c = self.c
        if not c.rc_fresh():
            return 0.0
        x = (c.rc[2] - 1500) / 500.0
        dz = CLIMB_DEADZONE
        if abs(x) < dz:
            return 0.0
        up = c.params["PILOT_SPEED_UP"] / 100.0
        dn = (c.params["PILOT_SPEED_DN"] or c.params["PILOT_SPEED_UP"]) / 100.0
        x = (abs(x) - dz) / (1 - dz) * (1 if x > 0 else -1)
        return x * (up if x > 0 else dn)

    def sticks(self) -> tuple[float, float, float]:
        """Roll, pitch and yaw sticks in -1..1."""
        c = self.c
        if not c.rc_fresh():
            return 0.0, 0.0, 0.0
        f = lambda v: max(-1.0, min(1.0, (v - 1500) / 500.0))  # noqa: E731
        return f(c.rc[0]), f(c.rc[1]), f(c.rc[3])

    def lean_and_yaw_rate(self) -> tuple[float, float, float]:
        """Roll and pitch (rad, up to ANGLE_MAX) and yaw rate (rad/s, up to ATC_RATE_Y_MAX)."""
        p = self.c.params
        r, pt, y = self.sticks()
        amax = math.radians(p["ANGLE_MAX"] / 100.0)
        return r * amax, pt * amax, y * math.radians(p["ATC_RATE_Y_MAX"])

    def velocity_and_yaw_rate(self) -> tuple[float, float, float]:
        """North and east velocity (m/s, up to LOIT_SPEED, in the body's heading) and yaw rate."""
        c = self.c
        r, pt, y = self.sticks()
        v = c.params["LOIT_SPEED"] / 100.0
        fwd, right = -pt * v, r * v
        yaw = c.est.euler_rad[2]
        return (
            fwd * math.cos(yaw) - right * math.sin(yaw),
            fwd * math.sin(yaw) + right * math.cos(yaw),
            y * math.radians(c.params["ATC_RATE_Y_MAX"]),
        )
