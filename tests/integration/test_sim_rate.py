"""SIM_RATE_HZ (as ArduPilot's): the quadcopter's physics rate, read when it is built."""

from __future__ import annotations

import pytest

from autopilot.params import ParamError
from autopilot.sitl.copter import SimVehicle


def _takeoff(v: SimVehicle, seconds: float) -> None:
    s = v.stack
    assert v.run_until(lambda: s.est.position_ok, 60)
    assert s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0
    s.takeoff(10.0)
    v.run_for(seconds)


def test_default_is_1200_hz():
    v = SimVehicle()
    assert v.params["SIM_RATE_HZ"] == 1200
    assert v.sched.base_rate_hz == 1200
    assert {t.name: t.rate_hz for t in v.sched.tasks}["physics"] == 1200


def test_a_lower_physics_rate_flies_the_same_takeoff():
    """At 400 Hz (physics at the control rate) the takeoff to 10 m ends within 0.3 m of the
    1200 Hz flight's height, in fewer physics steps."""
    fast, ref = SimVehicle(seed=2, extra_params={"SIM_RATE_HZ": 400}), SimVehicle(seed=2)
    _takeoff(fast, 12.0)
    _takeoff(ref, 12.0)
    assert fast.sched.base_rate_hz == 400 and abs(fast.time_s - ref.time_s) <= 1 / 400
    assert abs(-ref.x[2] - 10.0) < 0.5
    assert abs(fast.x[2] - ref.x[2]) < 0.3
    assert fast.x != ref.x  # a different integration, not the same run


@pytest.mark.parametrize("bad", [1000, 600, 1300])
def test_a_rate_that_is_not_a_multiple_of_400_hz_is_refused(bad):
    with pytest.raises(ParamError, match="multiple of 400"):
        SimVehicle(extra_params={"SIM_RATE_HZ": bad})
    v = SimVehicle()
    with pytest.raises(ParamError, match="multiple of 400"):
        v.params.set("SIM_RATE_HZ", bad)
    assert v.params["SIM_RATE_HZ"] == 1200  # the old value stays


def test_a_new_rate_takes_effect_at_the_next_start(tmp_path):
    v = SimVehicle()
    v.params.set("SIM_RATE_HZ", 800, save=False)
    assert v.sched.base_rate_hz == 1200  # read at start, as the scheduler's base rate
    f = tmp_path / "rate.parm"
    f.write_text("SIM_RATE_HZ 800\n")
    assert SimVehicle(params_file=str(f)).sched.base_rate_hz == 800
