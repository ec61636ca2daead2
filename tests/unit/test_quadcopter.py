"""Seed 002 quadcopter plant: hover point (check C-1), ground contact, free fall, motor lag,
torque signs, integrator order and derivatives() against step()."""

from __future__ import annotations

import math

import pytest

from autopilot.frames import euler_to_quat
from plants.common.integrators import euler_step, rk4_step
from plants.copter.model import Quadcopter
from plants.copter.seed import SEED_002 as P

NO_WIND = [0.0, 0.0, 0.0]


def _airborne(w=(0.0, 0.0, 0.0, 0.0), alt_m=50.0, yaw=0.0):
    q = Quadcopter()
    x = q.initial_state(yaw)
    x[2] = -alt_m
    x[13:17] = list(w)
    return q, x


def test_hover_rotor_speed_matches_seed_check_c1():
    w = P.hover_rotor_speed_rads
    assert w == pytest.approx(math.sqrt(P.mass_kg * P.gravity_mps2 / (4 * P.kf_n_s2)), rel=1e-15)
    assert abs(w - 1717.29) < 0.01


def test_hover_thrust_per_rotor_is_a_quarter_of_the_weight():
    w = P.hover_rotor_speed_rads
    assert P.kf_n_s2 * w * w == pytest.approx(P.mass_kg * P.gravity_mps2 / 4, rel=1e-12)
    assert P.kf_n_s2 * w * w == pytest.approx(3.185, abs=5e-4)


def test_hover_command_maps_to_hover_rotor_speed():
    q = Quadcopter()
    assert q.rotor_speed_command(P.hover_thrust_frac) == pytest.approx(P.hover_rotor_speed_rads, rel=1e-12)
    assert q.rotor_speed_command(0.0) == 0.0
    assert q.rotor_speed_command(math.nan) == 0.0
    assert q.rotor_speed_command(1.5) == P.rotor_speed_max_rads


def test_four_rotors_at_hover_speed_level_give_zero_vertical_acceleration():
    wh = P.hover_rotor_speed_rads
    q, x = _airborne((wh,) * 4)
    d = q.derivatives(0.0, x, [P.hover_thrust_frac] * 4 + NO_WIND)
    assert abs(d[5]) < 1e-9
    assert max(abs(v) for v in d[3:5] + d[10:13]) < 1e-12  # no horizontal force, no torque
    assert max(abs(v) for v in d[13:17]) < 1e-6  # rotors at their command


def test_at_rest_on_the_ground_with_zero_thrust_it_never_falls_through():
    q = Quadcopter()
    x = q.initial_state(yaw_rad=0.4)
    u = [0.0] * 4 + NO_WIND
    dt = 0.001
    for k in range(1000):
        x = q.step(k * dt, x, u, dt)
        assert x[2] <= 0.0
    assert x[2] == 0.0 and x[5] == 0.0
    assert max(abs(v) for v in x[0:6]) == 0.0
    f = q.specific_force_frd(x, u)
    assert f == pytest.approx((0.0, 0.0, -P.gravity_mps2), abs=1e-12)


def test_free_fall_accelerates_at_g_and_reads_zero_specific_force():
    q, x = _airborne(alt_m=100.0)
    u = [0.0] * 4 + NO_WIND
    assert q.derivatives(0.0, x, u)[5] == P.gravity_mps2
    assert q.specific_force_frd(x, u) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    dt = 0.001
    for k in range(100):
        x = q.step(k * dt, x, u, dt)
    t = 0.1
    assert x[5] == pytest.approx(P.gravity_mps2 * t, rel=2e-3)  # drag only at 1 m/s
    assert x[2] == pytest.approx(-100.0 + 0.5 * P.gravity_mps2 * t * t, abs=1e-3)


def test_motor_lag_reaches_63_percent_after_one_time_constant():
    q, x = _airborne()
    u = [0.5] * 4 + NO_WIND
    wc = q.rotor_speed_command(0.5)
    dt = 0.001
    n = round(P.motor_tau_s / dt)
    for k in range(n):
        x = q.step(k * dt, x, u, dt)
    frac = x[13] / wc
    assert frac == pytest.approx(1.0 - math.exp(-1.0), rel=0.02)
    assert x[13] == x[14] == x[15] == x[16]


def _one_rotor_pair_differential(faster: int, slower: int, inertia_kgm2: float):
    """Derivatives with rotor `faster` (1-based) 50 rad/s above hover and `slower` 50 below,
    and the angular acceleration one arm's thrust difference gives about that inertia."""
    wh = P.hover_rotor_speed_rads
    speeds = [wh] * 4
    speeds[faster - 1], speeds[slower - 1] = wh + 50.0, wh - 50.0
    q, x = _airborne(tuple(speeds))
    d = q.derivatives(0.0, x, [P.hover_thrust_frac] * 4 + NO_WIND)
    return d, P.kf_n_s2 * P.arm_m * ((wh + 50.0) ** 2 - (wh - 50.0) ** 2) / inertia_kgm2


def test_rotor_4_faster_than_rotor_2_gives_positive_roll_acceleration():
    d, expected = _one_rotor_pair_differential(4, 2, P.ixx_kgm2)
    assert d[10] == pytest.approx(expected, rel=1e-12)
    assert d[10] > 0.0 and abs(d[11]) < 1e-12


def test_rotor_1_faster_than_rotor_3_gives_positive_pitch_acceleration():
    d, expected = _one_rotor_pair_differential(1, 3, P.iyy_kgm2)
    assert d[11] == pytest.approx(expected, rel=1e-12)
    assert d[11] > 0.0 and abs(d[10]) < 1e-12


def test_rotors_1_and_3_faster_give_positive_yaw_acceleration():
    wh = P.hover_rotor_speed_rads
    q, x = _airborne((wh + 50.0, wh - 50.0, wh + 50.0, wh - 50.0))
    d = q.derivatives(0.0, x, [P.hover_thrust_frac] * 4 + NO_WIND)
    assert d[12] > 0.0


def test_tilted_thrust_accelerates_towards_the_tilt():
    wh = P.hover_rotor_speed_rads
    q, x = _airborne((wh,) * 4)
    x[6:10] = euler_to_quat(0.0, math.radians(-10.0), 0.0)  # nose down
    d = q.derivatives(0.0, x, [P.hover_thrust_frac] * 4 + NO_WIND)
    assert d[3] == pytest.approx(P.gravity_mps2 * math.sin(math.radians(10.0)), rel=1e-9)


def _decay_error(step, dt, t_end=1.0):
    def f(t, x, u):
        return [-x[0]]

    x = [1.0]
    n = round(t_end / dt)
    for k in range(n):
        x = step(f, k * dt, x, (), dt)
    return abs(x[0] - math.exp(-t_end))


def test_rk4_error_falls_16_fold_when_dt_halves():
    ratio = _decay_error(rk4_step, 0.1) / _decay_error(rk4_step, 0.05)
    assert ratio == pytest.approx(16.0, rel=0.1)


def test_euler_error_falls_2_fold_when_dt_halves():
    ratio = _decay_error(euler_step, 0.01) / _decay_error(euler_step, 0.005)
    assert ratio == pytest.approx(2.0, rel=0.05)


def test_derivatives_agree_with_central_difference_of_step():
    q = Quadcopter()
    x = (
        [1.0, 2.0, -30.0, 3.0, -1.0, 0.5]
        + list(euler_to_quat(0.1, -0.2, 0.5))
        + [0.3, -0.2, 0.1, 1500.0, 1600.0, 1700.0, 1800.0]
    )
    u = [0.4, 0.5, 0.45, 0.6, 2.0, -1.0, 0.3]
    h = 1e-5
    xp = q.step(0.0, x, u, h)
    xm = q.step(0.0, x, u, -h)
    d = q.derivatives(0.0, x, u)
    assert len(d) == 17
    for i, (a, b, di) in enumerate(zip(xp, xm, d)):
        assert (a - b) / (2 * h) == pytest.approx(di, rel=1e-6, abs=1e-6), q.state_names[i]


def test_unrolled_rk4_equals_generic_rk4_of_the_rigid_body_derivative():
    """The hot-path integrator is the same arithmetic as RK4 over `_rigid_deriv`."""
    import math as _m

    from plants.copter.model import Quadcopter as _Q

    q = _Q()
    x = q.initial_state()
    x[2], x[3], x[5] = -5.0, 1.0, -0.3
    x[6:10] = [0.99, 0.05, -0.08, 0.1]
    x[10:13] = [0.2, -0.1, 0.3]
    x[13:17] = [1700.0, 1750.0, 1690.0, 1720.0]
    u = [0.44, 0.45, 0.43, 0.46, 1.0, 2.0, 0.1]
    dt = 1 / 1200
    wc = q._speed_commands(u)
    ah, a1 = _m.exp(-0.5 * dt / q.params.motor_tau_s), _m.exp(-dt / q.params.motor_tau_s)
    w0 = x[13:17]
    wh = [c + (w - c) * ah for w, c in zip(w0, wc)]
    w1 = [c + (w - c) * a1 for w, c in zip(w0, wc)]
    f, h2, x13 = q._rigid_deriv, dt / 2, x[:13]
    k1 = f(x13, w0, u)
    k2 = f([a + h2 * b for a, b in zip(x13, k1)], wh, u)
    k3 = f([a + h2 * b for a, b in zip(x13, k2)], wh, u)
    k4 = f([a + dt * b for a, b in zip(x13, k3)], w1, u)
    generic = [xi + dt / 6 * (a + 2 * (b + c) + d) for xi, a, b, c, d in zip(x13, k1, k2, k3, k4)]
    assert q._rk4(x, w0, wh, w1, u, dt) == pytest.approx(generic, abs=1e-12)
