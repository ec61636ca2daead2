"""LQR in the closed loop: hover, steps, in-flight switching with PID (bumpless), weights
changed from a GCS, refused designs and the seed's presets."""

from __future__ import annotations

import math

import pytest
from support import Harness, m

from autopilot.analysis.metrics import step_metrics
from autopilot.vehicles.copter.params import LQR_Q_NAMES

# Largest tick-to-tick motor-output change (thrust fraction) in the 0.2 s after a switch.
# Measured by bench/step_responses.py (seed 7, hover): PID->LQR 0.011-0.014, LQR->PID
# 0.020-0.024, against 0.014-0.026 between ticks before a switch (sensor noise).
SWITCH_STEP_BOUND = 0.04


def hover(ctrl: int, seed: int = 7) -> Harness:
    h = Harness(seed=seed, extra_params={"CTRL_TYPE": ctrl})
    h.takeoff(10.0)
    h.run(4.0)
    return h


def test_lqr_hover_holds_altitude_and_position():
    h = hover(1)
    assert h.c.law == "lqr"
    x0 = (h.v.x[0], h.v.x[1])
    alts, drift = [], []
    h.until(lambda: alts.append(-h.v.x[2]) or drift.append(math.hypot(h.v.x[0] - x0[0], h.v.x[1] - x0[1])), 20.0)
    assert max(abs(a - 10.0) for a in alts) < 0.6
    assert max(drift) < 1.0


@pytest.mark.parametrize("dist,max_over", [(5.0, 10.0), (20.0, 5.0)])
def test_lqr_guided_steps(dist, max_over):
    h = hover(1, seed=3)
    p = h.c.est.pos_ned_m
    h.c.guided_position(p[0] + dist, p[1], p[2])
    t0, t, y = h.v.time_s, [], []
    h.until(lambda: (t.append(h.v.time_s - t0), y.append(h.c.est.pos_ned_m[0]))[0] is None and False, 12.0)
    sm = step_metrics(t, y, p[0], p[0] + dist)
    assert sm.overshoot_pct < max_over
    assert abs(sm.final - (p[0] + dist)) < 0.3


def _switch(h: Harness, to: int) -> tuple[float, float]:
    steps, prev = [], list(h.c.outputs)

    def rec():
        nonlocal prev
        steps.append(max(abs(a - b) for a, b in zip(h.c.outputs, prev)))
        prev = list(h.c.outputs)
        return False

    h.until(rec, 1.0)
    before = max(steps[1:])
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"CTRL_TYPE", to, m.MAV_PARAM_TYPE_INT32))
    steps.clear()
    h.until(rec, 0.2)
    return max(steps), before


def test_switching_in_flight_is_bumpless_and_announced():
    h = hover(0)
    assert h.c.law == "pid"
    jump, before = _switch(h, 1)
    assert h.c.law == "lqr"
    assert jump < SWITCH_STEP_BOUND
    jump2, before2 = _switch(h, 0)
    assert h.c.law == "pid"
    assert jump2 < SWITCH_STEP_BOUND
    h.run(3.0)
    assert abs(-h.v.x[2] - 10.0) < 0.6
    texts = h.statustexts()
    assert "Control law: LQR" in texts and "Control law: PID cascade" in texts
    laws = [v.value for v in h.gcs.of_type("NAMED_VALUE_INT") if v.name == "CTRL_LAW"]
    assert 1 in laws and laws[-1] == 0


def test_weight_change_redesigns_and_a_refused_design_keeps_the_old_gains():
    h = hover(1)
    k0 = h.c.lqr.design.Kx.copy()
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"LQR_Q_IN", 0.0, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.1)
    echo = [v for v in h.gcs.of_type("PARAM_VALUE") if v.param_id == "LQR_Q_IN"]
    assert echo and echo[-1].param_value == pytest.approx(0.2)  # the old value, refused
    assert any(t.startswith("Param refused: LQR design refused") for t in h.statustexts())
    assert (h.c.lqr.design.Kx == k0).all()
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"LQR_Q_N", 4.0, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.1)
    assert h.c.params["LQR_Q_N"] == 4.0
    assert abs(h.c.lqr.design.Kx[0, 0]) > abs(k0[0, 0])  # heavier position weight, stiffer gain
    h.run(2.0)
    assert abs(-h.v.x[2] - 10.0) < 0.6


@pytest.mark.parametrize("preset", [1, 2, 3])
def test_seed_presets_load_and_design(preset):
    from autopilot.vehicles.copter.params import LQR_PRESETS

    h = Harness(seed=1)
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"LQR_PRESET", preset, m.MAV_PARAM_TYPE_INT32))
    h.run(0.1)
    q, r = LQR_PRESETS[preset]
    assert [h.c.params[n] for n in LQR_Q_NAMES] == pytest.approx(q)
    assert h.c.params["LQR_R_M1"] == pytest.approx(r[0])
    assert max(abs(h.c.lqr.design.poles)) < 1.0


def test_lqr_refused_when_no_design_exists():
    from autopilot.params import ParamError

    h = Harness(seed=1)
    h.c.lqr = None
    with pytest.raises(ParamError, match="not available"):
        h.c.params.set("CTRL_TYPE", 1)
    assert h.c.params["CTRL_TYPE"] == 0
