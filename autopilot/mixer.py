"""Multicopter mixer: normalised roll, pitch, yaw and collective throttle to per-motor thrust
fractions, with ArduPilot's priorities (attitude over yaw over throttle) and limit flags
that the controllers use for anti-windup."""
from __future__ import annotations

from dataclasses import dataclass

from autopilot.airframe import RotorLayout

ROLL_PITCH_SCALE = 0.5   # roll = 1 moves opposite motors by +-0.5 of full thrust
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

    def mix(self, throttle: float, roll: float, pitch: float, yaw: float) -> list[float]:
        lim = self.limits
        lim.roll_pitch = lim.yaw = lim.throttle_lower = lim.throttle_upper = False
        thr = min(max(throttle, 0.0), 1.0)
        if thr != throttle:
            lim.throttle_lower = throttle < 0.0
            lim.throttle_upper = throttle > 1.0
        rp = [ROLL_PITCH_SCALE * (roll * r + pitch * p) for r, p in zip(self.rf, self.pf)]
        span = max(rp) - min(rp)
        if span > 1.0:                       # attitude alone exceeds the motor range
            k = 1.0 / span
            rp = [v * k for v in rp]
            lim.roll_pitch = True
        yw = [YAW_SCALE * yaw * y for y in self.yf]
        # yaw gets the headroom attitude leaves (conservative: half the unused span)
        yaw_room = 0.5 * max(0.0, 1.0 - min(span, 1.0))
        ymax = max(abs(v) for v in yw)
        if ymax > yaw_room:
            k = yaw_room / ymax if ymax > 0 else 0.0
            yw = [v * k for v in yw]
            lim.yaw = True
        d = [a + b for a, b in zip(rp, yw)]
        hi, lo = max(d), min(d)
        t = thr
        if t + hi > 1.0:
            t = 1.0 - hi
            lim.throttle_upper = True
        if t + lo < 0.0:
            t = -lo
            lim.throttle_lower = True
        return [min(max(t + v, 0.0), 1.0) for v in d]
