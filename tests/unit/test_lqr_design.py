"""Trim, linearisation and LQR design: analytic references, refusals, anti-windup, seeding."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from autopilot.control.linearize import TrimError, linearize, trim
from autopilot.control.lqr import LqrController, LqrDesignError, design

G, L, MASS, C = 9.81, 0.7, 1.5, 0.3


def pendulum(t, x, u):
    """theta'' = -g/L sin(theta) - c theta' + u/(m L^2)."""
    return [x[1], -G / L * math.sin(x[0]) - C * x[1] + u[0] / (MASS * L * L)]


def test_linearisation_reproduces_the_analytic_jacobian_to_1e_6():
    x0 = [0.3, 0.2]
    sys = linearize(pendulum, x0, [0.5], ["theta_rad", "omega_rads"], ["torque_nm"])
    A_exact = np.array([[0.0, 1.0], [-G / L * math.cos(0.3), -C]])
    B_exact = np.array([[0.0], [1.0 / (MASS * L * L)]])
    assert np.max(np.abs(np.asarray(sys.A) - A_exact)) < 1e-6
    assert np.max(np.abs(np.asarray(sys.B) - B_exact)) < 1e-6
    assert list(sys.state_labels) == ["theta_rad", "omega_rads"] and list(sys.input_labels) == ["torque_nm"]


def test_trim_finds_the_holding_torque():
    tr = trim(pendulum, [0.3, 0.0], [0.0], free_u=[0])
    assert tr.u[0] == pytest.approx(MASS * G * L * math.sin(0.3), abs=1e-8)


def test_square_trim_by_newton_lands_on_the_least_squares_root():
    """One free input, one zeroed derivative (omega_dot): Newton's path; the same root as
    scipy's least_squares (the path a bounded trim takes) to a few ulp."""
    from scipy.optimize import least_squares

    newton = trim(pendulum, [0.3, 0.0], [0.0], free_u=[0], zero_derivs=[1])
    lsq = least_squares(lambda z: [pendulum(0.0, [0.3, 0.0], z)[1]], [0.0], xtol=1e-14, ftol=1e-14, gtol=1e-14)
    assert newton.u[0] == pytest.approx(lsq.x[0], rel=1e-14)
    assert newton.u[0] == pytest.approx(MASS * G * L * math.sin(0.3), rel=1e-12)
    assert newton.residual <= 1e-15
    with pytest.raises(TrimError, match="no trim: residual"):  # no root: Newton fails, least squares reports
        trim(lambda t, x, u: [x[1], 1.0 + u[0] ** 2], [0.3, 0.0], [0.0], free_u=[0], zero_derivs=[1])


def test_trim_that_the_actuator_cannot_hold_is_refused_with_the_residual():
    with pytest.raises(TrimError, match="no trim: residual"):
        trim(pendulum, [0.3, 0.0], [0.0], free_u=[0], bounds_u=([-0.1], [0.1]))


def test_quadcopter_hover_linearisation_matches_the_seed_model():
    from autopilot.sitl.lqr_models import quad_hover_model
    from plants.copter.seed import SEED_002 as p

    hm = quad_hover_model(p)
    A, B = np.asarray(hm.sys.A), np.asarray(hm.sys.B)
    assert hm.u_trim == pytest.approx([p.hover_thrust_frac] * 4, abs=1e-9)
    assert A[3, 7] == pytest.approx(-p.gravity_mps2, abs=1e-6)  # x'' = -g theta (seed C-4)
    assert A[4, 6] == pytest.approx(p.gravity_mps2, abs=1e-6)  # y'' = +g phi
    tmax = p.kf_n_s2 * p.rotor_speed_max_rads**2
    assert B[5, :] == pytest.approx([-tmax / p.mass_kg] * 4, rel=1e-6)
    assert B[9, 3] == pytest.approx(p.arm_m * tmax / p.ixx_kgm2, rel=1e-6)
    assert B[9, 1] == pytest.approx(-p.arm_m * tmax / p.ixx_kgm2, rel=1e-6)
    assert B[10, 0] == pytest.approx(p.arm_m * tmax / p.iyy_kgm2, rel=1e-6)


def double_integrator():
    return ct.ss([[0, 1], [0, 0]], [[0], [1]], np.eye(2), np.zeros((2, 1)), states=["x", "v"], inputs=["a"])


def test_design_is_stable_and_equals_dlqr_on_the_augmented_model():
    sys = double_integrator()
    dt = 0.01
    d = design(sys, [1.0, 0.1, 0.5], [0.2], dt, integrate=[0])
    assert np.max(np.abs(d.poles)) < 1.0
    sd = ct.c2d(sys, dt)
    Aa = np.block([[np.asarray(sd.A), np.zeros((2, 1))], [dt * np.array([[1.0, 0.0]]), np.eye(1)]])
    Ba = np.vstack([np.asarray(sd.B), [[0.0]]])
    K, _, _ = ct.dlqr(Aa, Ba, np.diag([1.0, 0.1, 0.5]), np.diag([0.2]))
    assert np.hstack([d.Kx, d.Kz]) == pytest.approx(np.asarray(K), rel=1e-9)


def test_uncontrollable_plant_is_refused():
    sys = ct.ss([[0, 1, 0], [0, 0, 0], [0, 0, -1]], [[0], [1], [0]], np.eye(3), np.zeros((3, 1)))
    with pytest.raises(LqrDesignError, match="not controllable"):
        design(sys, [1, 1, 1], [1], 0.01)


@pytest.mark.parametrize(
    "Q,R,msg",
    [
        ([1, 1], [0.0], "R > 0"),
        ([1, float("nan")], [1], "finite"),
        ([1, -1], [1], "Q >= 0"),
        ([1, 1, 1], [1], "Q needs 2"),
    ],
)
def test_bad_weights_are_refused(Q, R, msg):
    with pytest.raises(LqrDesignError, match=msg):
        design(double_integrator(), Q, R, 0.01)


def test_unobservable_integrator_is_refused_as_not_stabilising():
    with pytest.raises(LqrDesignError):
        design(double_integrator(), [1.0, 0.1, 0.0], [0.2], 0.01, integrate=[0])


def test_integrator_does_not_wind_up_while_saturated():
    d = design(double_integrator(), [1.0, 0.1, 0.5], [0.2], 0.01, integrate=[0])
    c = LqrController(d, [0.0], [-1.0], [1.0])
    e = np.array([-50.0, 0.0])  # far below the reference: wants +u, saturates
    for _ in range(200):
        u = c.update(e, e[:1])
    assert u[0] == 1.0 and c.saturated[0]
    assert np.all(c.z == 0.0)  # it never integrated while pinned
    e = np.array([0.01, 0.0])  # now the error asks the other way
    c.update(e, e[:1])
    assert c.z[0] != 0.0


def test_seed_makes_the_first_output_equal_the_given_one():
    d = design(double_integrator(), [1.0, 0.1, 0.5], [0.2], 0.01, integrate=[0])
    c = LqrController(d, [0.2], [-1.0], [1.0])
    e = np.array([0.3, -0.1])
    c.seed(e, [0.37])
    assert c.unsaturated(e)[0] == pytest.approx(0.37, abs=1e-12)
