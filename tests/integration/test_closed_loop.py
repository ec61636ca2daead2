"""Closed loop in one process, simulated time: hover hold, steps, the estimator's error, landing."""

from __future__ import annotations

import math

import pytest
from support import Harness, m

from autopilot.analysis.metrics import step_metrics
from autopilot.frames import quat_to_euler
from autopilot.vehicles.copter import modes as md


@pytest.fixture(scope="module")
def hovering():
    h = Harness(seed=11)
    h.takeoff(10.0)
    return h


def test_hover_holds_altitude_and_position_for_30_s(hovering):
    h = hovering
    alts, horiz = [], []
    x0 = (h.v.x[0], h.v.x[1])

    def rec():
        alts.append(-h.v.x[2])
        horiz.append(math.hypot(h.v.x[0] - x0[0], h.v.x[1] - x0[1]))
        return False

    h.until(rec, 30.0)
    assert max(abs(a - 10.0) for a in alts) < 0.6  # truth altitude within 0.6 m of 10 m
    assert max(horiz) < 1.0  # truth drift under 1 m
    assert h.c.armed and h.c.landed_state == 2


def test_estimation_error_stays_bounded_in_flight(hovering):
    err = hovering.v.est_error
    assert len(err.rows) > 200
    assert err.max(1) < 1.2  # horizontal, m (GPS error 0.3 m 1-sigma, correlated)
    assert err.max(2) < 0.8  # vertical, m (baro 0.2 m noise plus a pressure offset)
    assert err.max(3) < math.radians(3.0)


def _hover(seed=3):
    h = Harness(seed=seed)
    h.takeoff(10.0)
    h.run(3.0)
    return h


def test_roll_step_in_alt_hold_rises_in_under_0_4_s():
    h = _hover()
    h.c.set_rc([1500, 1500, 1500, 1500], h.v.sched.time_us)
    assert h.c.set_mode(md.ALT_HOLD)[0] == 0
    h.run(1.0)
    target = (1595 - 1500) / 500 * math.radians(30)
    h.c.set_rc([1595, 1500, 1500, 1500], h.v.sched.time_us)
    t0, t, y = h.v.time_s, [], []
    h.until(lambda: (t.append(h.v.time_s - t0), y.append(quat_to_euler(h.v.x[6:10])[0]))[0] is None and False, 1.5)
    sm = step_metrics(t, y, y[0], target)
    assert 0.15 < sm.rise_s < 0.4
    assert sm.overshoot_pct < 25.0
    assert abs(h.c.est.euler_rad[0] - target) < 0.01  # the loop holds the estimated angle


@pytest.mark.parametrize("dist_m", [5.0, 20.0])
def test_guided_position_step_overshoots_less_than_5_percent(dist_m):
    h = _hover()
    p = h.c.est.pos_ned_m
    assert h.c.guided_position(p[0] + dist_m, p[1], p[2])[0] == 0
    t0, t, y = h.v.time_s, [], []
    h.until(lambda: (t.append(h.v.time_s - t0), y.append(h.c.est.pos_ned_m[0]))[0] is None and False, 12.0)
    sm = step_metrics(t, y, p[0], p[0] + dist_m)
    assert sm.overshoot_pct < 5.0
    assert abs(sm.final - (p[0] + dist_m)) < 0.3


def test_altitude_step_of_5_m_settles_within_5_s():
    h = _hover()
    p = h.c.est.pos_ned_m
    a0 = -p[2]
    assert h.c.guided_position(p[0], p[1], p[2] - 5.0)[0] == 0
    t0, t, y = h.v.time_s, [], []
    h.until(lambda: (t.append(h.v.time_s - t0), y.append(-h.c.est.pos_ned_m[2]))[0] is None and False, 10.0)
    sm = step_metrics(t, y, a0, a0 + 5.0)
    assert sm.overshoot_pct < 10.0
    assert sm.settling_s < 5.0


def test_land_touches_down_gently_and_disarms():
    h = _hover()
    vd_max = []
    assert h.command(m.MAV_CMD_NAV_LAND).result == m.MAV_RESULT_ACCEPTED
    assert h.c.mode.number == md.LAND
    assert h.until(lambda: (vd_max.append(h.v.x[5]), not h.c.armed)[1], 60.0)
    assert h.v.x[2] == 0.0  # on the ground, not below it
    assert max(vd_max) < 2.0  # descent never faster than 2 m/s
    h.run(0.1)  # let the MAVLink task send the events
    texts = h.statustexts()
    assert "Landed" in texts and "Disarming motors: landed" in texts


def test_rtl_returns_home_and_lands_within_2_m():
    h = _hover()
    p = h.c.est.pos_ned_m
    h.c.guided_position(p[0] + 25.0, p[1] + 10.0, p[2])
    h.run(12.0)
    assert math.hypot(h.v.x[0], h.v.x[1]) > 20.0
    assert h.command(m.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == 0
    assert h.until(lambda: not h.c.armed, 120.0)
    assert math.hypot(h.v.x[0], h.v.x[1]) < 2.0
    assert h.v.x[2] == 0.0


def test_armed_on_the_ground_disarms_after_disarm_delay():
    h = Harness(seed=5)
    h.wait_position()
    h.c.set_mode(md.GUIDED)
    assert h.c.arm() == (0, None)
    t_arm = h.v.time_s
    assert h.until(lambda: not h.c.armed, 15.0)
    assert 9.95 < h.v.time_s - t_arm < 10.05  # DISARM_DELAY = 10 s


def test_motors_stopped_and_ground_holds_vehicle_before_arming():
    h = Harness(seed=6)
    h.run(5.0)
    assert h.c.outputs == [0.0, 0.0, 0.0, 0.0]
    assert h.v.x[2] == 0.0 and h.v.x[5] == 0.0
