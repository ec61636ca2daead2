"""The seed 000 control laws as pure objects: the LQR designed by the shared
`autopilot.control.lqr.design` against the gains the digest derived (§6.2, continuous MATLAB
`lqr` convention), and the PID pair's units, signs, saturation and anti-windup."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.control.lqr import LqrDesignError, design
from autopilot.sitl.airship_model import seed_trim
from autopilot.vehicles.airship.laws import (
    SEED_LQR_Q,
    SEED_LQR_R_CODE,
    SEED_LQR_R_TEXT,
    ActuatorLimits,
    LongState,
    LongTarget,
    SeedLqrLaw,
    SeedPidLaw,
    TrimPoint,
    lqr_model,
)

# digest §6.2, elevator x2 (our decided factor), rows [T (N); de (deg)], columns [u, w, theta, q, x_e, h]
K_TEXT = np.array(
    [[3.5081, -127.7901, 528.8161, 60.0192, 1.4326, 89.1503], [-1.1331, -42.3490, 151.2936, 4.8169, -0.2819, 4.5301]]
)
K_CODE = np.array(
    [[8.4801, -213.0449, 1082.5581, 136.6826, 4.4521, 283.1592], [-1.1400, -41.8326, 149.5639, 4.7954, -0.2832, 4.4521]]
)
LIMITS = ActuatorLimits(0.0, 12.0, 25.0)


@pytest.fixture(scope="module")
def tr():
    return seed_trim()


def _point(tr):
    return TrimPoint(tr.x, tr.thrust_n, tr.mu_deg, tr.elevator_deg)


@pytest.mark.parametrize("R,K", [(SEED_LQR_R_TEXT, K_TEXT), (SEED_LQR_R_CODE, K_CODE)])
def test_lqr_gain_from_the_shared_design_matches_the_continuous_gain(tr, R, K):
    d = design(lqr_model(tr.sys), SEED_LQR_Q, R, 0.001)  # discrete at 1 kHz ~ continuous
    assert np.max(np.abs(d.Kx - K) / np.maximum(np.abs(K), 1.0)) < 2e-3


def test_lqr_closed_loop_poles_match_the_digest(tr):
    d = design(lqr_model(tr.sys), SEED_LQR_Q, SEED_LQR_R_TEXT, 0.02)
    s = np.log(d.poles.astype(complex)) / 0.02
    want = [-0.8766 + 0.6080j, -0.4583 + 2.4326j, -0.1767 + 0.1718j]
    for w in want:
        assert min(abs(s - w)) < 2e-3


def test_regression_lqr_without_the_along_track_feedback_is_still_stable(tr):
    """We feed x_e back with zero error (the airship flies a speed, not a point). The seed
    gives no figure for this: -0.4528 is the project's own slowest pole, pinned."""
    law = SeedLqrLaw(tr.sys, _point(tr), LIMITS, 0.02)
    m = law.model
    K = law.design.Kx.copy()
    K[:, 4] = 0.0
    ev = np.linalg.eigvals(np.asarray(m.A) - np.asarray(m.B) @ K)
    assert sum(1 for e in ev if abs(e) < 1e-9) == 1  # x_e itself, unobserved
    assert max(e.real for e in ev if abs(e) > 1e-9) == pytest.approx(-0.4528, abs=2e-3)


def test_lqr_at_trim_commands_trim_and_speed_hold_ignores_along_track_position(tr):
    law = SeedLqrLaw(tr.sys, _point(tr), LIMITS, 0.02, xe_mode=0)
    for xe in (1234.0, -50.0):
        c = law.update(LongState(*tr.x[:4], xe, 10.0), LongTarget(tr.x[0], 10.0), tr.mu_deg, 0.02)
        assert (c.thrust_n, c.elevator_deg) == pytest.approx((tr.thrust_n, tr.elevator_deg), abs=1e-9)
        assert c.mu_deg == tr.mu_deg


def test_lqr_station_keeping_point_moves_at_the_trim_ground_speed(tr):
    law = SeedLqrLaw(tr.sys, _point(tr), LIMITS, 0.02, xe_mode=1, xe_err_max_m=5.0)
    c0 = law.update(LongState(*tr.x[:4], 100.0, 10.0), LongTarget(tr.x[0], 10.0), tr.mu_deg, 0.02)
    assert c0.thrust_n == pytest.approx(tr.thrust_n, abs=1e-9)  # starts where the airship is
    # the airship stays put for 1 s: the point is 6 m ahead, clamped to 5 m, so thrust rises by K_xe * 5
    for _ in range(50):
        c = law.update(LongState(*tr.x[:4], 100.0, 10.0), LongTarget(tr.x[0], 10.0), tr.mu_deg, 0.02)
    assert law.xe_ref == pytest.approx(100.0 + 6.0 * 1.0, abs=1e-6)
    assert c.thrust_n == pytest.approx(tr.thrust_n + law.design.Kx[0, 4] * 5.0, rel=1e-9)
    law.reset()
    c = law.update(LongState(*tr.x[:4], 300.0, 10.0), LongTarget(tr.x[0], 10.0), tr.mu_deg, 0.02)
    assert c.thrust_n == pytest.approx(tr.thrust_n, abs=1e-9) and law.xe_ref == 300.0


def test_lqr_below_the_target_adds_thrust_and_saturates_at_the_limit(tr):
    law = SeedLqrLaw(tr.sys, _point(tr), LIMITS, 0.02, xe_mode=0)
    c = law.update(LongState(*tr.x[:4], 0.0, 9.99), LongTarget(tr.x[0], 10.0), tr.mu_deg, 0.02)
    assert c.thrust_n == pytest.approx(tr.thrust_n + law.design.Kx[0, 5] * 0.01, rel=1e-9)
    c = law.update(LongState(*tr.x[:4], 0.0, 0.0), LongTarget(tr.x[0], 10.0), tr.mu_deg, 0.02)
    assert c.thrust_n == LIMITS.thrust_max_n


def test_lqr_refuses_negative_weights(tr):
    law = SeedLqrLaw(tr.sys, _point(tr), LIMITS, 0.02)
    before = law.design.Kx.copy()
    with pytest.raises(LqrDesignError):
        law.redesign((1, 1, 10, 10, 1, -5), SEED_LQR_R_TEXT)
    assert np.array_equal(law.design.Kx, before)  # the old gain flies on


def test_pid_at_trim_commands_trim(tr):
    law = SeedPidLaw(_point(tr), LIMITS)
    c = law.update(LongState(*tr.x[:4], 0.0, 5.0), LongTarget(tr.x[0], 5.0), tr.mu_deg, 0.02)
    assert (c.thrust_n, c.elevator_deg) == pytest.approx((tr.thrust_n, tr.elevator_deg), abs=1e-12)


def test_pid_gains_act_in_radians_and_positive_elevator_climbs(tr):
    law = SeedPidLaw(_point(tr), LIMITS)
    c = law.update(LongState(*tr.x[:4], 0.0, 0.0), LongTarget(tr.x[0], 0.5), tr.mu_deg, 0.02)
    # first call: the derivative is seeded (no kick), P = 0.1752 * 0.5 m rad, I one step
    want = tr.elevator_deg + math.degrees(0.1752 * 0.5 + 0.0001113 * 0.5 * 0.02)
    assert c.elevator_deg == pytest.approx(want, rel=1e-9)


def test_pid_speed_loop_is_a_pi_on_u_about_trim_thrust(tr):
    law = SeedPidLaw(_point(tr), LIMITS)
    c = law.update(LongState(tr.x[0] - 0.5, *tr.x[1:4], 0.0, 0.0), LongTarget(tr.x[0], 0.0), tr.mu_deg, 0.02)
    assert c.thrust_n == pytest.approx(tr.thrust_n + 1.9943 * 0.5 + 0.82755 * 0.5 * 0.02, rel=1e-9)


def test_pid_saturates_and_stops_integrating_into_the_limit(tr):
    law = SeedPidLaw(_point(tr), LIMITS)
    s = LongState(*tr.x[:4], 0.0, 0.0)
    for _ in range(500):
        c = law.update(s, LongTarget(tr.x[0], 50.0), tr.mu_deg, 0.02)
    assert c.elevator_deg == LIMITS.elevator_max_deg
    i_sat = law.alt.integrator
    for _ in range(500):
        law.update(s, LongTarget(tr.x[0], 50.0), tr.mu_deg, 0.02)
    assert law.alt.integrator == pytest.approx(i_sat, abs=1e-12)
