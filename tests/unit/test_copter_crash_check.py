"""The quadcopter's crash check (autopilot/vehicles/copter/crash.py, ArduCopter's crash_check):
a copter lying on its side disarms after 2 s and not before, FS_CRASH_CHECK 0 keeps it armed,
and a lean that accelerates the vehicle (a controlled manoeuvre) is no crash."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from autopilot.frames import euler_to_quat
from autopilot.stack import EMERGENCY
from autopilot.vehicles.copter.crash import CRASH_TRIGGER_S, CrashCheck

NAV_DT = 0.01  # 400 Hz / NAV_DIVIDER 4


class FakeCopter(SimpleNamespace):
    def __init__(self, roll=0.0, accel=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), fs=1, law="pid", roll_t=0.0):
        super().__init__(
            armed=True,
            landed=False,
            law=law,
            roll_t=roll_t,
            pitch_t=0.0,
            acc_ref=(0.0, 0.0),
            params={"FS_CRASH_CHECK": fs},
            texts=[],
            disarms=[],
            est=SimpleNamespace(
                q_ned_frd=euler_to_quat(roll, 0.0, 0.3),
                euler_rad=(roll, 0.0, 0.3),
                accel_ned_mps2=accel,
                vel_ned_mps=vel,
            ),
        )

    def say(self, severity, text):
        self.texts.append((severity, text))

    def disarm(self, force=False, reason=""):
        self.disarms.append((force, reason))
        self.armed = False


def _run(c: FakeCopter, seconds: float) -> tuple[CrashCheck, float | None]:
    """Run the check `seconds`; returns it and the time it disarmed (None if it never did)."""
    check = CrashCheck(c)
    for k in range(1, round(seconds / NAV_DT) + 1):
        if check.update(NAV_DT):
            return check, k * NAV_DT
    return check, None


def test_a_copter_on_its_side_disarms_after_two_seconds_not_before():
    c = FakeCopter(roll=math.radians(90.0))
    check, t = _run(c, 1.98)
    assert t is None and c.armed and c.texts == []
    c = FakeCopter(roll=math.radians(90.0))
    check, t = _run(c, 5.0)
    assert t == pytest.approx(CRASH_TRIGGER_S, abs=NAV_DT / 2)
    assert c.disarms == [(True, "crash")] and not c.armed
    assert c.texts == [(EMERGENCY, "Crash: Disarming: AngErr=90>30, Accel=0.0<3.0")]


def test_fs_crash_check_0_never_disarms():
    c = FakeCopter(roll=math.radians(90.0), fs=0)
    _, t = _run(c, 10.0)
    assert t is None and c.armed and c.texts == []


@pytest.mark.parametrize(
    "kw",
    [
        {"roll": math.radians(40.0), "accel": (0.0, 3.5, 0.0)},  # a lean that accelerates: flying
        {"roll": math.radians(40.0), "vel": (0.0, 11.0, 0.0)},  # faster than 10 m/s
        {"roll": math.radians(40.0), "roll_t": math.radians(25.0)},  # asked for: 15 deg error
        {"roll": math.radians(14.0), "roll_t": math.radians(-20.0)},  # leaning under 15 deg
    ],
)
def test_what_is_not_a_crash(kw):
    c = FakeCopter(**kw)
    check, t = _run(c, 6.0)
    assert t is None and c.armed
    assert check.longest_s < 0.5  # the 1 Hz filtered acceleration takes 0.3 s to pass 3 m/s/s


def test_a_state_feedback_law_is_judged_against_the_lean_its_reference_acceleration_needs():
    c = FakeCopter(roll=math.radians(40.0), law="lqr", roll_t=math.radians(40.0))  # a stale PID target
    _, t = _run(c, 3.0)
    assert t == pytest.approx(CRASH_TRIGGER_S, abs=NAV_DT / 2)  # level wanted: 40 deg off
    c = FakeCopter(roll=math.radians(40.0), law="lqr")
    c.acc_ref = (-math.sin(0.3) * 9.80665 * math.tan(math.radians(40.0)), math.cos(0.3) * 9.80665 * math.tan(0.7))
    _, t = _run(c, 3.0)
    assert t is None  # the reference asks for that lean to the right


def test_a_short_spell_resets_the_timer():
    c = FakeCopter(roll=math.radians(90.0))
    check = CrashCheck(c)
    for _ in range(3):
        for _ in range(150):  # 1.5 s on its side ...
            assert not check.update(NAV_DT)
        c.est.q_ned_frd, c.est.euler_rad = euler_to_quat(0.0, 0.0, 0.3), (0.0, 0.0, 0.3)
        check.update(NAV_DT)  # ... then level for one sample
        c.est.q_ned_frd, c.est.euler_rad = euler_to_quat(math.radians(90.0), 0.0, 0.3), (math.radians(90.0), 0.0, 0.3)
    assert c.armed and check.longest_s == pytest.approx(1.5, abs=0.011)
