"""Attitude controller after AC_AttitudeControl: quaternion attitude error -> angle P with a
square-root (acceleration-limited) shaper -> body-rate PIDs -> normalised torques."""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.control.pid import Pid, PidGains
from autopilot.frames import euler_to_quat, quat_mul


def sqrt_controller(error: float, p: float, accel_max: float) -> float:
    """ArduPilot's sqrt controller: linear P near zero, constant deceleration beyond."""
    if accel_max <= 0.0 or p <= 0.0:
        return p * error
    linear = accel_max / (p * p)
    if abs(error) <= linear:
        return p * error
    return math.copysign(math.sqrt(2.0 * accel_max * (abs(error) - 0.5 * linear)), error)


@dataclass(frozen=True)
class AttitudeGains:
    ang_p: tuple[float, float, float]  # roll, pitch, yaw angle P (1/s)
    accel_max_rads2: tuple[float, float, float]
    rate_max_rads: tuple[float, float, float]
    rate: tuple[PidGains, PidGains, PidGains]


class AttitudeController:
    """`update` turns an attitude target (and optional yaw-rate target) into normalised
    roll/pitch/yaw torque commands for the mixer."""

    def __init__(self, gains: AttitudeGains) -> None:
        self.gains = gains
        self.rate_pids = [Pid(g) for g in gains.rate]
        self.rate_target = [0.0, 0.0, 0.0]
        self._qt_key: tuple[float, float, float] | None = None
        self._qt = (1.0, 0.0, 0.0, 0.0)

    def set_gains(self, gains: AttitudeGains) -> None:
        self.gains = gains
        for pid, g in zip(self.rate_pids, gains.rate):
            pid.set_gains(g)

    def reset(self) -> None:
        for pid in self.rate_pids:
            pid.reset()

    def angle_to_rate(
        self, q_est, roll_t: float, pitch_t: float, yaw_t: float, yaw_rate_ff: float = 0.0
    ) -> list[float]:
        """Body-rate targets from the rotation that takes the estimate to the target."""
        key = (roll_t, pitch_t, yaw_t)
        if key != self._qt_key:  # targets change at the navigation rate only
            self._qt_key, self._qt = key, euler_to_quat(roll_t, pitch_t, yaw_t)
        qt = self._qt
        w, x, y, z = q_est
        e = quat_mul((w, -x, -y, -z), qt)
        if e[0] < 0.0:
            e = (-e[0], -e[1], -e[2], -e[3])
        s = math.sqrt(e[1] * e[1] + e[2] * e[2] + e[3] * e[3])
        if s > 1e-9:
            ang = 2.0 * math.atan2(s, e[0])
            k = ang / s
            err = (e[1] * k, e[2] * k, e[3] * k)
        else:
            err = (2.0 * e[1], 2.0 * e[2], 2.0 * e[3])
        g = self.gains
        ap, am, rm = g.ang_p, g.accel_max_rads2, g.rate_max_rads
        r0 = sqrt_controller(err[0], ap[0], am[0])
        r1 = sqrt_controller(err[1], ap[1], am[1])
        r2 = sqrt_controller(err[2], ap[2], am[2]) + yaw_rate_ff
        lim = rm[0]
        if lim > 0.0:
            r0 = max(-lim, min(lim, r0))
        lim = rm[1]
        if lim > 0.0:
            r1 = max(-lim, min(lim, r1))
        lim = rm[2]
        if lim > 0.0:
            r2 = max(-lim, min(lim, r2))
        out = [r0, r1, r2]
        self.rate_target = out
        return out

    def rate_to_torque(self, rates_meas, dt_s: float, limit_rp: bool, limit_yaw: bool) -> list[float]:
        t = self.rate_target
        pids = self.rate_pids
        return [
            pids[0].update(t[0], rates_meas[0], dt_s, limit_rp) + pids[0].ff(),
            pids[1].update(t[1], rates_meas[1], dt_s, limit_rp) + pids[1].ff(),
            pids[2].update(t[2], rates_meas[2], dt_s, limit_yaw) + pids[2].ff(),
        ]
