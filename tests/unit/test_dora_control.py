"""DORA gains (seed 001 §3-§4) and the pure control/estimation objects."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from autopilot.vehicles.dora.design import DesignError, DoraGains, design, linear_model
from autopilot.vehicles.dora.estimation import DoraEstimator
from autopilot.vehicles.dora.laws import LqrLaw, Reference, Weathervane, mix_surge_first
from autopilot.vehicles.dora.study import build_design
from plants.dora.model import SEED_OPERATING_POINT, Dora


@pytest.fixture(scope="module")
def d():
    return build_design()


def test_lqr_from_the_seeds_starting_weights_at_the_seeds_point():
    # seed §3.2: Q(x, y) = 100, R = I, at the u = v = 3 m/s linearisation (digest §9 check 9)
    sys = linear_model(Dora().horizontal_derivatives, SEED_OPERATING_POINT)
    dd = design(sys, DoraGains(r_lqr=1.0))
    assert dd.ctrb_rank == 6
    assert dd.K.shape == (2, 6)
    assert np.max(np.abs(dd.lqr_poles)) < 1.0


def test_kalman_gain_is_the_limit_of_the_seeds_recursion(d):
    """Eq.30-33 iterated from P = I until K stops changing (seed §4.2) gives dlqe's gain."""
    g = d.gains
    n = d.Ad.shape[0]
    C = np.eye(n)[:3]
    Q = np.diag(g.kf_q) * g.dt
    R = np.diag([g.kf_r[0] * g.gps_hold, g.kf_r[1] * g.gps_hold, g.kf_r[2]])
    P1 = np.eye(n)
    K_prev = np.zeros((n, 3))
    for _ in range(200000):
        P2 = d.Ad @ P1 @ d.Ad.T + Q  # (30), C_d = I
        K = P2 @ C.T @ np.linalg.inv(C @ P2 @ C.T + R)  # (31)
        P1 = (np.eye(n) - K @ C) @ P2  # (32)
        if np.max(np.abs(K - K_prev)) < 1e-12:
            break
        K_prev = K
    # dlqe gives the predictor gain A K of the recursion's filter gain K
    assert d.L_kf == pytest.approx(d.Ad @ K, abs=1e-8)


def test_pole_placement_puts_the_observer_poles_where_asked(d):
    w = d.gains.obs_pole_rads
    want = np.sort(np.exp(-w * (1.0 + 0.1 * np.arange(9)) * d.gains.dt))
    assert np.sort(np.real(d.obs_poles)) == pytest.approx(want, abs=1e-6)
    assert np.max(np.abs(np.imag(d.obs_poles))) < 1e-9


def test_kalman_observers_are_stable(d):
    assert np.max(np.abs(d.kf_poles)) < 1.0
    assert np.max(np.abs(d.kf6_poles)) < 1.0


def test_bad_design_numbers_are_refused(d):
    sys = linear_model(Dora().headwind_model(3.0), (0.0,) * 6)
    with pytest.raises(DesignError):
        design(sys, replace(d.gains, obs_pole_rads=-1.0))
    with pytest.raises(DesignError):
        design(sys, replace(d.gains, kf_r=(0.0, 1.0, 1.0)))
    with pytest.raises(DesignError):
        design(sys, replace(d.gains, r_lqr=float("nan")))


@pytest.mark.parametrize("config", [1, 2, 3])
def test_observers_converge_on_noise_free_measurements(d, config):
    """The plant coasting from 1 m/s at heading 30 deg in still air, exact fixes held for 1 s;
    the estimator starts at rest 3 m off. After 300 s it has the position (within the 1 s hold
    and half a metre), the heading and the surge speed."""
    from plants.common.integrators import rk4_step

    plant = Dora()
    psi = math.radians(30.0)
    x = [0.0, 0.0, psi, 1.0, 0.0, 0.0, 10.0, 0.0]
    est = DoraEstimator(d, config)
    est.reset(3.0, -3.0, psi)
    for k in range(30000):
        if k % 100 == 0:
            fix = (x[0], x[1])
        est.update(fix, x[2], (0.0, 0.0), psi)
        x = rk4_step(plant.derivatives, 0.0, x, [0.0] * 5, 0.01)
    s = est.state()
    assert math.hypot(s[0] - x[0], s[1] - x[1]) < 0.5 + x[3]
    assert s[2] == pytest.approx(x[2], abs=1e-3)
    assert s[3] == pytest.approx(x[3], abs=0.05)


def test_estimator_drops_a_nan_sample(d):
    est = DoraEstimator(d, 2)
    est.reset(0.0, 0.0, 0.0)
    est.update((float("nan"), 0.0), 0.0, (0.0, 0.0))
    assert all(math.isfinite(v) for v in est.state())
    with pytest.raises(ValueError):
        DoraEstimator(d, 4)


def test_lqr_law_pushes_back_towards_the_target(d):
    law = LqrLaw(d.K, -10.0, 10.0)
    t1, t2 = law.update((5.0, 0.0, 0.0, 0.0, 0.0, 0.0), Reference(0.0, 0.0, 0.0))
    assert t1 + t2 < 0.0  # north of target: thrust back
    # the same error seen with the reference heading turned 90 deg is a sideways error
    # (5 m north of the target, facing east = 5 m to the ship's left = 5 m west at heading 0)
    t1, t2 = law.update((5.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0), Reference(0.0, 0.0, math.pi / 2))
    assert (t1, t2) == pytest.approx(law.update((0.0, -5.0, 0.0, 0.0, 0.0, 0.0), Reference(0.0, 0.0, 0.0)), abs=1e-9)
    assert abs(t1 - t2) == pytest.approx(20.0, abs=1e-6)  # the full differential, +-10 N
    # a small sideways error stays inside the limits: the differential is K's sway column
    s1, s2 = law.update((0.1, 0.0, math.pi / 2, 0.0, 0.0, 0.0), Reference(0.0, 0.0, math.pi / 2))
    assert s1 - s2 == pytest.approx(0.1 * (d.K[0, 1] - d.K[1, 1]), rel=1e-6)
    assert (t1 - t2) * (s1 - s2) > 0.0 and abs(s1 - s2) > 0.5
    assert abs(t1 + t2) < 1e-9
    ref = Reference(0, 0, 0)
    assert law.update((500.0, 0, 0, 0, 0, 0), ref) == law.update((20.0, 0, 0, 0, 0, 0), ref)


def test_mixer_keeps_the_common_thrust_and_gives_up_yaw():
    assert mix_surge_first(3.0, 4.0, -10, 10) == (3.0, 4.0)
    # mean 10 is held to 7 (30 % yaw reserve), the differential gets the 3 N left each side
    t1, t2 = mix_surge_first(18.0, 2.0, -10, 10)
    assert (t1, t2) == pytest.approx((10.0, 4.0))
    t1, t2 = mix_surge_first(14.0, -2.0, -10, 10)  # mean 6 kept, diff 16 -> 8
    assert (t1 + t2) / 2 == pytest.approx(6.0) and t1 - t2 == pytest.approx(8.0)
    assert mix_surge_first(float("nan"), 1.0, -10, 10) == (0.0, 0.0)


def test_weathervane_follows_the_heading_with_its_time_constant():
    v = Weathervane(10.0)
    v.reset(0.0)
    for _ in range(1000):  # 10 s at 100 Hz
        ref = v.update(1.0, 0.01)
    assert ref == pytest.approx(1.0 - math.exp(-1.0), abs=0.01)
    hold = Weathervane(0.0)
    hold.reset(0.2)
    assert hold.update(1.0, 0.01) == 0.2
