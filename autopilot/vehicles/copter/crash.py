"""ArduCopter's crash check (crash_check.cpp): a copter that is armed and flying in an
angle-stabilised mode (all of this stack's modes) and that for CRASH_TRIGGER_S on end
- leans more than CRASH_LEAN_MIN_DEG,
- is more than CRASH_ANGLE_ERR_DEG from the lean it is asked for (the angle between the
  wanted and the actual thrust axis),
- accelerates less than CRASH_ACCEL_MAX_MPS2 (its earth-frame acceleration, gravity removed,
  low-passed at 1 Hz: a controlled lean accelerates, a copter lying on its side does not) and
- moves slower than CRASH_SPEED_MAX_MPS
is taken to have crashed: "Crash: Disarming: AngErr=..>30, Accel=..<3.0" (EMERGENCY) and the
motors are disarmed. FS_CRASH_CHECK 0 turns it off, 1 (ArduCopter's default) disarms.

The lean asked for is the PID cascade's attitude target; a state-feedback law (LQR, SFB-Fuzzy)
has none, so for it the lean its reference acceleration needs stands in (level in a hover)."""

from __future__ import annotations

import math

from autopilot.frames import euler_to_quat, rotate_frd_to_ned
from autopilot.stack import EMERGENCY

CRASH_TRIGGER_S = 2.0
CRASH_ANGLE_ERR_DEG = 30.0
CRASH_LEAN_MIN_DEG = 15.0
CRASH_SPEED_MAX_MPS = 10.0
CRASH_ACCEL_MAX_MPS2 = 3.0
ACCEL_FILTER_HZ = 1.0
GRAVITY = 9.80665


def thrust_axis(q) -> tuple[float, float, float]:
    """The body's down axis in NED (the direction opposite to thrust) of a unit quaternion."""
    return rotate_frd_to_ned(q, (0.0, 0.0, 1.0))


def angle_between(a, b) -> float:
    dot = max(-1.0, min(1.0, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]))
    return math.acos(dot)


class CrashCheck:
    def __init__(self, copter) -> None:
        self.c = copter
        self.timer_s = 0.0
        self.longest_s = 0.0  # the longest run of crash-like samples so far (for tests, logs)
        self.acc_f = [0.0, 0.0, 0.0]
        self.angle_err_deg = 0.0

    def wanted_lean(self) -> tuple[float, float]:
        c = self.c
        if c.law == "pid":
            return c.roll_t, c.pitch_t
        y = c.est.euler_rad[2]
        a_fwd = c.acc_ref[0] * math.cos(y) + c.acc_ref[1] * math.sin(y)
        a_right = -c.acc_ref[0] * math.sin(y) + c.acc_ref[1] * math.cos(y)
        pitch = math.atan(-a_fwd / GRAVITY)
        return math.atan(a_right * math.cos(pitch) / GRAVITY), pitch

    def update(self, dt_s: float) -> bool:
        """One check at the navigation rate; True if it disarmed the copter now."""
        c = self.c
        e = c.est
        k = dt_s / (dt_s + 1.0 / (2.0 * math.pi * ACCEL_FILTER_HZ))
        for i in range(3):
            self.acc_f[i] += k * (e.accel_ned_mps2[i] - self.acc_f[i])
        if not c.armed or c.landed or not c.params["FS_CRASH_CHECK"]:
            self.timer_s = 0.0
            return False
        actual = thrust_axis(e.q_ned_frd)
        lean = math.degrees(angle_between(actual, (0.0, 0.0, 1.0)))
        roll_t, pitch_t = self.wanted_lean()
        wanted = thrust_axis(euler_to_quat(roll_t, pitch_t, e.euler_rad[2]))
        self.angle_err_deg = math.degrees(angle_between(actual, wanted))
        acc = math.sqrt(sum(a * a for a in self.acc_f))
        speed = math.sqrt(sum(v * v for v in e.vel_ned_mps))
        if (
            acc >= CRASH_ACCEL_MAX_MPS2
            or lean <= CRASH_LEAN_MIN_DEG
            or self.angle_err_deg <= CRASH_ANGLE_ERR_DEG
            or speed >= CRASH_SPEED_MAX_MPS
        ):
            self.timer_s = 0.0
            return False
        self.timer_s += dt_s
        self.longest_s = max(self.longest_s, self.timer_s)
        if self.timer_s < CRASH_TRIGGER_S - 1e-9:
            return False
        self.timer_s = 0.0
        c.say(
            EMERGENCY,
            f"Crash: Disarming: AngErr={self.angle_err_deg:.0f}>{CRASH_ANGLE_ERR_DEG:.0f}, "
            f"Accel={acc:.1f}<{CRASH_ACCEL_MAX_MPS2:.1f}",
        )
        c.disarm(force=True, reason="crash")
        return True
