"""The 747 plant: the seed's linear model inside it, the kinematics and surfaces it adds,
and the sensors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plants.b747.model import B747Lateral
from plants.b747.seed import SEED_003, SEED_003_CONSISTENT, B747Params
from plants.b747.sensors import Ahrs, RateGyro, SideslipVane
from plants.common.integrators import rk4_step


def fly(plant, x, u, seconds, dt=0.01):
    for k in range(int(round(seconds / dt))):
        x = plant.constrain(rk4_step(plant.derivatives, k * dt, x, u, dt))
    return x


def test_lateral_derivatives_are_the_seed_state_space_with_the_surface_positions():
    plant = B747Lateral()
    rng = np.random.default_rng(7)
    A, B = np.array(plant.A), np.array(plant.B)
    for _ in range(5):
        x = plant.initial_state()
        x[0:4] = rng.normal(0, 0.3, 4).tolist()
        x[7], x[8] = rng.uniform(-0.2, 0.2, 2).tolist()
        d = plant.derivatives(0.0, x, [0.3, -0.3, 0, 0, 0, 0, 0])  # commands do not act directly
        want = A @ np.array(x[0:4]) + B @ np.array(x[7:9])
        assert np.allclose(d[0:4], want, atol=1e-12)


def test_a_gust_equal_to_the_motion_leaves_no_aerodynamic_moment():
    """Eq.33-40: forces follow the air-relative v, p, r, so v = v_g, p = p_g, r = r_g
    leaves only the kinematic terms (-r and g phi in row 1)."""
    plant = B747Lateral()
    x = plant.initial_state()
    x[0:3] = [2.0, 0.05, -0.03]
    d = plant.derivatives(0.0, x, [0, 0, 2.0, 0.05, -0.03, 0, 0])
    assert d[1] == pytest.approx(0.0, abs=1e-12) and d[2] == pytest.approx(0.0, abs=1e-12)
    assert d[0] == pytest.approx(plant.A[0][2] * -0.03, abs=1e-12)


def test_straight_flight_covers_u0_per_second_on_its_heading_and_wind_drifts_it():
    plant = B747Lateral()
    x = fly(plant, plant.initial_state(math.radians(90.0)), [0, 0, 0, 0, 0, 3.0, 0.0], 10.0)
    assert x[6] == pytest.approx(857.5, abs=1e-6)  # east at 85.75 m/s
    assert x[5] == pytest.approx(30.0, abs=1e-6)  # 3 m/s northerly drift
    assert x[4] == pytest.approx(math.radians(90.0))


def test_heading_integrates_yaw_rate_and_wraps():
    plant = B747Lateral()
    x = plant.initial_state(math.radians(179.0))
    x[2] = math.radians(1.0)  # r, held by pinning the other states' effect
    d = plant.derivatives(0.0, x, [0] * 7)
    assert d[4] == pytest.approx(math.radians(1.0))
    x[4] = math.pi + 0.1
    assert plant.constrain(x)[4] == pytest.approx(-math.pi + 0.1)


def test_surfaces_stop_at_their_travel_and_move_at_most_at_their_rate():
    p = SEED_003
    plant = B747Lateral()
    x = plant.initial_state()
    prev = x[8]
    worst = 0.0
    for k in range(300):
        x = plant.constrain(rk4_step(plant.derivatives, k * 0.01, x, [-1.0, 1.0, 0, 0, 0, 0, 0], 0.01))
        worst = max(worst, abs(x[8] - prev) / 0.01)
        prev = x[8]
    assert x[8] == pytest.approx(p.rudder_max_rad, abs=1e-9)
    assert x[7] == pytest.approx(-p.aileron_max_rad, abs=1e-9)
    assert worst <= p.rudder_rate_rads * 1.0001
    assert worst > 0.95 * p.rudder_rate_rads


def test_consistent_form_uses_the_v_form_kinematic_terms():
    c = B747Lateral(SEED_003_CONSISTENT)
    assert c.A[0][2] == pytest.approx(-85.75) and c.A[0][3] == pytest.approx(9.81)
    assert B747Lateral().A[0][2] == pytest.approx(-1.0)
    with pytest.raises(ValueError):
        B747Params(form="beta")


def test_sensors_quantise_and_repeat_with_the_same_seed():
    def samples(seed):
        rng = np.random.default_rng(seed)
        g, a, v = RateGyro(rng), Ahrs(rng), SideslipVane(rng)
        return [(g.sample(k, 0.01, 0.02), a.sample(k, 0.1, 1.0), v.sample(k, 85.8, 0.01)) for k in range(5)]

    s1, s2, s3 = samples(1), samples(1), samples(2)
    assert s1 == s2 and s1 != s3
    lsb = RateGyro.GYRO_Q.lsb
    assert lsb == pytest.approx(math.radians(500.0) / 65536)
    for g, a, v in s1:
        steps = (g.gyro_frd_rads[2] - RateGyro.GYRO_Q.lo) / lsb
        assert steps == pytest.approx(round(steps), abs=1e-6)  # on the quantiser's grid
        assert abs(g.gyro_frd_rads[2] - 0.02) < 0.005
        assert abs(a.roll_rad - 0.1) < 0.01 and abs(v.sideslip_rad - 0.01) < 0.01
        assert v.airspeed_mps == pytest.approx(85.8, abs=0.01)
