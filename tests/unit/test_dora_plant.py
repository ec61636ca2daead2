"""Seed 001 DORA plant and parameter set: the seed's numbers, the scaling from seed 000, the
linearisation at the seed's operating point (digest §9 checks 1, 2, 5-8)."""

from __future__ import annotations

import math
from dataclasses import replace

import control as ct
import numpy as np
import pytest

from autopilot.control.linearize import linearize
from plants.dora import seed as D
from plants.dora.model import HORIZONTAL_INPUTS, HORIZONTAL_STATES, SEED_OPERATING_POINT, Dora


def lin(plant, op=SEED_OPERATING_POINT):
    return linearize(plant.horizontal_derivatives, op, [0.0, 0.0], HORIZONTAL_STATES, HORIZONTAL_INPUTS)


def rank_ctrb(sys) -> int:
    return int(np.linalg.matrix_rank(ct.ctrb(sys.A, sys.B)))


def test_geometry_and_scaling_numbers():
    # seed 001 §2.1 and §2.3.4; digest §9 check 7 (V^(2/3) = 6.4812 m^2, V^(1/3) = 2.5458 m)
    # the seed's geometry reaches the plant's equations: a spheroid of the seed's length and
    # equivalent diameter has the seed's volume; 1 N of differential thrust on the seed's
    # 1000 mm thruster spacing gives 2 x 0.5 m x 1 N of yaw moment at rest
    plant = Dora()
    assert math.pi / 6.0 * plant.params.length_m * D.D_EQ_M**2 == pytest.approx(16.5, abs=1e-9)
    x0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 100.0, 0.0]
    rdot = plant.derivatives(0.0, x0, [1.0, -1.0, 0.0, 0.0, 0.0])[5]
    assert rdot * plant.params.m33_kgm2 == pytest.approx(1.0 * 1.0, abs=1e-12)
    assert plant.params.volume_m3 == 16.5 and plant.params.length_m == 7.6
    assert D.VOLUME_M3 ** (2 / 3) == pytest.approx(6.4812, abs=1e-4)
    assert D.VOLUME_M3 ** (1 / 3) == pytest.approx(2.5458, abs=1e-4)
    # seed 000 volume (digest R12) and the ratios written in the parameter file
    assert D.V000_M3 == pytest.approx(9.265735, abs=1e-6)
    assert D.K_V == pytest.approx(1.78075, abs=1e-5)
    assert D.K_F == pytest.approx(1.46916, abs=1e-5)
    # neutral buoyancy 1.225 * 16.5; equivalent spheroid diameter (digest §10 item 2: 2.04 m)
    assert D.MASS_KG == pytest.approx(20.2125, abs=1e-4)
    assert D.D_EQ_M == pytest.approx(2.036, abs=1e-3)
    assert D.IZ_KGM2 == pytest.approx(123.27, abs=0.01)


def test_lamb_factors_reproduce_seed_000_values():
    # seed 000 digest §3.3: k1 = 0.0833471895, k2 = 0.8571224975, k3 = 0.6010294923
    k1, k2, k3 = D.lamb_factors(6.5, 1.65)
    assert (k1, k2, k3) == pytest.approx((0.0833471895, 0.8571224975, 0.6010294923), abs=1e-9)


def test_gps_error_budget_is_table_1_without_the_clock():
    # digest §9 check 1: Tab.1's terms sum to 14.0 m with the 1.2 m clock, RSS 8.13 m; the
    # sensor model keeps every term but the clock (Eq.34), so its terms must sum to 12.8 m and
    # their RSS must be 8.13 m less the clock in quadrature
    from plants.dora.sensors import GPS_SIGMA_M, GPS_TERMS

    clock = 1.2
    terms = [t[1] for t in GPS_TERMS]
    assert sorted(terms) == sorted((7.0, 0.7, 3.6, 1.5))
    assert sum(terms) + clock == pytest.approx(14.0, abs=1e-9)
    assert math.sqrt(sum(r * r for r in terms) + clock**2) == pytest.approx(8.13, abs=0.005)
    assert GPS_SIGMA_M * math.sqrt(2.0) == pytest.approx(math.sqrt(8.13**2 - clock**2), abs=0.01)


def test_linearisation_at_the_seeds_operating_point_is_controllable():
    # digest §9 checks 5-6: n = 6, m = 2, rank(Co) = 6 at x = y = psi = 0, u = v = 3, r = 0
    sys = lin(Dora())
    assert sys.A.shape == (6, 6) and sys.B.shape == (6, 2)
    assert rank_ctrb(sys) == 6
    # the kinematic heading coupling the digest derives (§4.3): dxdot/dpsi = -3, dydot/dpsi = +3
    assert sys.A[0, 2] == pytest.approx(-3.0, abs=1e-6)
    assert sys.A[1, 2] == pytest.approx(3.0, abs=1e-6)


def test_the_seeds_printed_yaw_moment_cannot_yaw_the_ship():
    # digest §2.6 / §4.3: with (T1 + T2) d12 the two B columns are equal, the ship has one
    # input, and rank 6 is lost (the digest finds 4 for the printed Eq.15 without heading
    # coupling; our body-axis kinematics keep that coupling, so one input still reaches 5)
    sys = lin(Dora(replace(D.SEED_001, seed_yaw_sum=True)))
    assert np.allclose(sys.B[:, 0], sys.B[:, 1])
    assert rank_ctrb(sys) == 5


def test_differential_thrust_yaws_right_when_the_left_motor_pushes_harder():
    p = Dora()
    d = p.derivatives(0.0, p.initial_state(10.0), [2.0, 0.0, 0.0, 0.0, 0.0])
    assert d[5] == pytest.approx(2.0 * 0.5 / p.params.m33_kgm2)  # (T1 - T2) d12 / 2 / m33
    assert d[3] == pytest.approx(2.0 / p.params.m11_kg)


def test_drag_at_six_metres_per_second_matches_the_parameter_note():
    # the parameter file states 13.1 N at 6 m/s (scaled C_X1), the basis of the thrust limits
    X, Y, N = Dora().aero(6.0, 0.0, 0.0)
    assert X == pytest.approx(-13.1, abs=0.05)
    assert Y == 0.0 and N == 0.0


def test_a_crosswind_turns_the_nose_into_the_wind():
    # wind from 15 deg on a still ship: air comes from the right front -> positive yaw moment
    p = Dora()
    wn, we = -4.0 * math.cos(math.radians(15)), -4.0 * math.sin(math.radians(15))
    d = p.derivatives(0.0, p.initial_state(10.0), [0.0, 0.0, 0.0, wn, we])
    assert d[5] > 0.0
    assert d[3] < 0.0  # pushed back


def test_neutral_buoyancy_and_the_altitude_axis():
    p = Dora()
    x = p.initial_state(10.0)
    assert p.derivatives(0.0, x, [0, 0, 0, 0, 0])[7] == 0.0
    up = p.derivatives(0.0, x, [0, 0, 5.0, 0, 0])[7]
    assert up == pytest.approx(5.0 / p.params.m22_kg)
    # on the ground it does not sink
    g = p.derivatives(0.0, p.initial_state(0.0), [0, 0, -5.0, 0, 0])
    assert g[6] == 0.0 and g[7] == 0.0


def test_thrust_limits_clamp():
    p = Dora()
    assert p.clamp_inputs(30.0, -30.0, 99.0) == (10.0, -10.0, 15.0)
