"""Multicopter mixer: normalised roll, pitch, yaw and collective throttle to per-motor thrust
fractions, with ArduPilot's priorities (attitude over yaw over throttle) and limit flags
that the controllers use for anti-windup."""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.airframe import RotorLayout

ROLL_PITCH_SCALE = 0.5  # roll = 1 moves opposite motors by +-0.5 of full thrust
YAW_SCALE = 0.25


@dataclass
class MotorLimits:
    roll_pitch: bool = False
    yaw: bool = False
    throttle_lower: bool = False
    throttle_upper: bool = False


class Mixer:
    """`mix` returns motor thrust fractions in [0, 1] and updates `limits`."""

    def __init__(self, layout: RotorLayout) -> None:
        self.layout = layout
        self.rf = layout.roll_factors()
        self.pf = layout.pitch_factors()
        self.yf = layout.yaw_factors()
        self.n = len(layout.rotors)
        self.limits = MotorLimits()
        self.nan_rejects = 0
        self._last_throttle = 0.0

    def mix(self, throttle: float, roll: float, pitch: float, yaw: float) -> list[float]:
        if not (math.isfinite(throttle) and math.isfinite(roll) and math.isfinite(pitch) and math.isfinite(yaw)):
            # a broken demand must not reach the motors: hold the last good throttle, level
            self.nan_rejects += 1
            throttle = self._last_throttle
            roll = pitch = yaw = 0.0
        self._last_throttle = throttle
        lim = self.limits
        lim.roll_pitch = lim.yaw = lim.throttle_lower = lim.throttle_upper = False
        thr = throttle
        if thr < 0.0:
            thr, lim.throttle_lower = 0.0, True
        elif thr > 1.0:
            thr, lim.throttle_upper = 1.0, True
        r, p = ROLL_PITCH_SCALE * roll, ROLL_PITCH_SCALE * pitch
        rp = [r * a + p * b for a, b in zip(self.rf, self.pf)]
        hi, lo = max(rp), min(rp)
        span = hi - lo
        if span > 1.0:  # attitude alone exceeds the motor range
            k = 1.0 / span
            rp = [v * k for v in rp]
            lim.roll_pitch = True
            span = 1.0
        # yaw gets the headroom attitude leaves (conservative: half the unused span)
        yaw_room = 0.5 * (1.0 - span)
        y = YAW_SCALE * yaw
        if abs(y) > yaw_room:
            y = yaw_room if y > 0 else -yaw_room
            lim.yaw = True
        d = [a + y * b for a, b in zip(rp, self.yf)]
        hi, lo = max(d), min(d)
        t = thr
        if t + hi > 1.0:
            t = 1.0 - hi
            lim.throttle_upper = True
        if t + lo < 0.0:
            t = -lo
            lim.throttle_lower = True
        out = []
        for v in d:
            v += t
            out.append(0.0 if v < 0.0 else 1.0 if v > 1.0 else v)
        return out
