"""The 747's control laws, observer and guidance as pure objects."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.params import ParamError, ParamStore
from autopilot.vehicles.b747 import design, guidance
from autopilot.vehicles.b747.controller import LateralController
from autopilot.vehicles.b747.laws import LateralState, Observer, ReferenceModel, StateFeedback
from autopilot.vehicles.b747.params import b747_specs, ctrl_type_spec
from plants.b747.seed import SEED_003, lateral_matrices

A, B, _ = (np.array(m) for m in lateral_matrices(SEED_003))
UMAX = (SEED_003.aileron_max_rad, SEED_003.rudder_max_rad)


def store(**kw):
    ps = ParamStore([ctrl_type_spec(), *b747_specs()])
    for k, v in kw.items():
        ps.set(k, v)
    return ps


def test_turn_trim_is_an_equilibrium_with_zero_sideslip():
    tr = design.turn_trim(A, B)
    r = 0.03
    xdot = A @ (r * tr.x_per_r) + B @ (r * tr.u_per_r)
    assert np.allclose(xdot, 0.0, atol=1e-12)
    assert tr.x_per_r[0] == 0.0 and tr.x_per_r[1] == 0.0
    # the published row 1 is -r + (g/u0) phi + Fy_dr/m dr = 0: the hybrid rudder side force
    # (u0 times the beta-form value) makes the bank 41 % steeper than u0/g for the same turn
    assert tr.phi_per_r / (85.75 / 9.81) == pytest.approx(1.0 - B[0, 1] * tr.u_per_r[1], rel=1e-9)


def test_regression_turn_trim_bank_ratio():
    """The project's own figure (the seed has no turn trim): 1.41 x u0/g."""
    tr = design.turn_trim(A, B)
    assert tr.phi_per_r / (85.75 / 9.81) == pytest.approx(1.41, abs=0.01)


def test_regression_roll_reference_zero_dynamics():
    """The project's own figure: the yaw-rate zero dynamics of the roll reference, -0.2267."""
    assert design.roll_reference(A, B).r_coef[1] == pytest.approx(-0.2267, abs=1e-4)


def test_roll_reference_is_feasible_and_ends_in_the_turn_trim():
    rr = design.roll_reference(A, B)
    tr = design.turn_trim(A, B)
    assert rr.r_coef[1] < 0.0  # stable yaw-rate zero dynamics
    # any (p, r, phi, p') with v = 0: the surfaces make v' = 0 and p' as asked, r' = r_coef . s
    s = np.array([0.02, 0.01, 0.1, -0.003])
    x = np.array([0.0, s[0], s[1], s[2]])
    xdot = A @ x + B @ (rr.u_coef @ s)
    assert xdot[0] == pytest.approx(0.0, abs=1e-12) and xdot[1] == pytest.approx(s[3], abs=1e-12)
    assert xdot[2] == pytest.approx(rr.r_coef @ s, abs=1e-12)
    # the filter, run to its end, is the steady coordinated turn at r_ref, and within its limits
    ref = ReferenceModel(rr, tr, 0.5, math.radians(2.0), math.radians(1.0), 0.02)
    r_ref = 0.03
    p_peak = 0.0
    for _ in range(5000):
        x_ref, u_ref = ref.step(r_ref)
        p_peak = max(p_peak, abs(x_ref[1]))
    assert x_ref == pytest.approx(r_ref * tr.x_per_r, abs=1e-6)
    assert u_ref == pytest.approx(r_ref * tr.u_per_r, abs=1e-6)
    assert p_peak == pytest.approx(math.radians(2.0), abs=1e-12)  # the roll-rate limit binds


def test_roll_reference_refuses_unstable_zero_dynamics():
    A2 = A.copy()
    A2[2, 2] = 1.0  # a yaw-rate row that diverges with v held at 0
    with pytest.raises(design.DesignError, match="zero dynamics"):
        design.roll_reference(A2, B)


def test_state_feedback_at_zero_rate_is_the_seeds_regulator_and_clips():
    K = design.lqr_gain(A, B, np.eye(4), 10 * np.eye(2))
    law = StateFeedback(K, design.turn_trim(A, B), UMAX)
    x = LateralState(0.5, 0.01, -0.02, 0.05)
    assert law.update(x, 0.0) == pytest.approx(tuple(-K @ x.vector()), abs=1e-12)
    big = LateralState(100.0, 0.0, 0.0, 0.0)
    da, dr = law.update(big, 0.0)
    assert abs(da) == pytest.approx(UMAX[0]) and abs(dr) == pytest.approx(UMAX[1])


def test_observer_converges_to_the_linear_plant_from_a_wrong_start():
    C = design.C_VR
    L = design.observer_lqr_gain(A, C, np.diag([30, 60, 1, 30.0]), 80 * np.eye(2))
    dt = 0.02
    F, G = design.discrete_observer(A, B, C, L, dt)
    obs = Observer(F, G)
    import control as ct

    plant_d = ct.c2d(ct.ss(A, B, np.eye(4), 0), dt)
    Ad, Bd = np.asarray(plant_d.A), np.asarray(plant_d.B)
    x = np.array([1.0, 0.02, -0.01, 0.1])
    for k in range(int(60 / dt)):
        u = np.array([0.01 * math.sin(0.1 * k * dt), 0.0])
        obs.update(u, C @ x)
        x = Ad @ x + Bd @ u
    assert np.max(np.abs(obs.xhat - x)) < 1e-3
    obs.update([math.nan, 0.0], [0.0, 0.0])  # a bad sample is skipped
    assert np.all(np.isfinite(obs.xhat))


def test_controller_designs_each_law_and_refuses_an_unplaceable_request():
    ps = store(CTRL_TYPE=2)
    c = LateralController(ps, A, B, UMAX, 0.02)
    eig = np.sort_complex(np.linalg.eigvals(A - B @ c.K))
    assert np.max(np.abs(eig - np.sort_complex(np.array(c.poles())))) < 1e-9
    ps.set("CTRL_TYPE", 1)
    assert np.allclose(c.K, design.lqr_gain(A, B, np.eye(4), 10 * np.eye(2)))
    with pytest.raises(design.DesignError):
        design.place_gain(A, B, [-0.5, -0.5, -0.5, -0.1])  # multiplicity 3 > rank B = 2
    with pytest.raises(design.DesignError):
        design.handling_poles(-0.8, 0.5, 1.2, -0.03)  # zeta >= 1 is not a Dutch-roll pair
    with pytest.raises(ParamError):
        ps.set("B7_PP_ROLL", 0.1)  # an unstable roll pole is out of range
    assert ps["B7_PP_ROLL"] == -0.8


def test_pid_cascade_rolls_right_for_a_right_bank_demand_and_rudder_yaws_right_for_a_right_rate():
    c = LateralController(store(CTRL_TYPE=0), A, B, UMAX, 0.02)
    level = LateralState(0.0, 0.0, 0.0, 0.0)
    da, dr = c.update(level, 0.02, 0.02)  # right turn: phi_ref > 0
    assert da > 0.0  # B(2,1) > 0: positive aileron rolls right
    assert dr < 0.0  # B(3,2) < 0: negative rudder yaws right


def test_heading_hold_takes_the_short_way_and_respects_the_rate_limit():
    assert guidance.heading_hold(math.radians(350), math.radians(10), 0.1, 1.0) == pytest.approx(
        0.1 * math.radians(-20)
    )
    assert guidance.heading_hold(math.radians(170), 0.0, 1.0, 0.05) == pytest.approx(0.05)


def test_l1_turns_back_towards_the_leg_and_is_quiet_on_it():
    g = guidance.L1Gains()
    leg = ((0.0, 0.0), (10000.0, 0.0))
    on = guidance.l1_waypoint(g, (5000.0, 0.0), (85.75, 0.0), *leg, r_max=0.05)
    assert on.r_ref == pytest.approx(0.0, abs=1e-12) and on.along_m == pytest.approx(5000.0)
    right = guidance.l1_waypoint(g, (5000.0, 500.0), (85.75, 0.0), *leg, r_max=0.05)
    assert right.r_ref < 0.0 and right.crosstrack_m == pytest.approx(500.0)
    behind = guidance.l1_waypoint(g, (-20000.0, 0.0), (-85.75, 0.0), *leg, r_max=0.05)
    assert abs(behind.r_ref) == pytest.approx(0.05)  # turning round, at the limit


def test_loiter_heads_for_the_circle_and_holds_its_turn_rate_on_it():
    r, d = guidance.loiter((40000.0, 0.0), (-85.75, 0.0), (0.0, 0.0), 4000.0, True, 0.15, 0.05)
    assert abs(r) < 0.01 and d == pytest.approx(40000.0)  # already flying at the centre
    r, _ = guidance.loiter((0.0, -4000.0), (85.75, 0.0), (0.0, 0.0), 4000.0, True, 0.15, 0.05)
    assert r == pytest.approx(85.75 / 4000.0, rel=1e-6)  # on the circle, clockwise, tangent
