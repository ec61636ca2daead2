"""Seed 000 reproductions from the airship plant's own derivatives through the shared trim and
linearisation (digest §9 R1-R15). Printed values: seed §3.1.1 (trim), eq. (3.1) (A), §3.1.2
(eigenvalues); tolerance +-1 in the last printed digit unless a line says otherwise."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from autopilot.sitl.airship_model import seed_trim, trim_state
from plants.airship.model import Airship, AirshipActuators
from plants.airship.seed import SEED_000

DIGIT4 = 1e-4 + 1e-12

# eq. (3.1) as printed, except A(4,4): the seed prints -0.5989, a digit swap (digest §5.3)
A_PRINTED = np.array(
    [
        [-0.2453, 0.5470, 0.2739, 0.0371, 0, 0],
        [0.0063, -0.1298, 0, 3.4996, 0, 0],
        [0, 0, 0, 1.0000, 0, 0],
        [0.0080, -1.4074, -0.7193, -0.5689, 0, 0],
        [0.9998, 0.0175, 0, 0, 0, 0],
        [0.0175, -0.9998, 6, 0, 0, 0],
    ]
)


@pytest.fixture(scope="module")
def tr():
    return seed_trim()


def test_mass_volume_and_virtual_masses_are_the_codes_values():
    p = SEED_000
    assert p.volume_m3 == pytest.approx(9.265734832681394, rel=1e-12)  # R12: not the table's 9.27
    assert p.mass_kg == pytest.approx(11.35052517003471, rel=1e-12)  # R12: not the table's 11.356
    k1, k2, k3 = p.lamb_factors()
    assert (k1, k2, k3) == pytest.approx((0.0833471895, 0.8571224975, 0.6010294923), abs=1e-9)  # R14
    mx, mz, jy = p.virtual_masses()
    assert (mx, mz, jy) == pytest.approx((12.29655954, 21.07931565, 65.63012060), abs=1e-7)


def test_weight_equals_buoyancy_so_pitch_alone_never_moves_it(tr):
    a = Airship()
    assert a.weight_n == pytest.approx(a.buoyancy_n, rel=1e-15)  # R15
    x = [0.0, 0.0, 0.3, 0.0, 0.0, 5.0]
    fx, fz, fm = a.forces(x, [0.0] * 7)
    assert fx == 0.0 and fz == 0.0  # G1 = G2 = 0 at any theta
    assert fm == pytest.approx(-SEED_000.cg_below_cv_m * a.weight_n * math.sin(0.3), rel=1e-12)
    assert a.derivatives(0.0, x, [0.0] * 7)[3] < 0.0  # the CG below the CV pulls the nose down


def test_trim_at_6_mps_gives_the_printed_mu_and_the_corrected_thrust(tr):
    assert tr.x[:4] == pytest.approx((5.99908617, 0.10471444, math.radians(1.0), 0.0), abs=1e-8)  # R1
    assert abs(tr.mu_deg - 1.6221) <= DIGIT4  # R2
    assert abs(tr.thrust_n - 4.4664) <= DIGIT4  # R3, corrected
    assert abs(tr.thrust_n - 4.4464) > 0.019  # the printed 4.4464 is a typo


def test_printed_thrust_cannot_balance_the_x_equation(tr):
    a = Airship()
    x = list(tr.x)
    fx_ok = a.forces(x, [*tr.u, 0, 0, 0, 0])[0]
    fx_printed = a.forces(x, [4.4464, tr.mu_deg, tr.elevator_deg, 0, 0, 0, 0])[0]
    assert abs(fx_ok) < 1e-9
    assert fx_printed == pytest.approx(-0.040, abs=1e-3)  # digest §5.2


def test_trim_elevator_reproduces_the_print_only_with_two_elevator_surfaces(tr):
    assert abs(tr.elevator_deg - (-2.2535)) <= DIGIT4  # R4 with the decided factor 2
    literal = seed_trim(replace(SEED_000, elevator_surfaces=1))
    assert abs(literal.elevator_deg - (-4.5071)) <= DIGIT4  # App. D as printed
    assert literal.mu_deg == pytest.approx(tr.mu_deg, abs=1e-9)
    assert literal.thrust_n == pytest.approx(tr.thrust_n, abs=1e-9)


def test_trim_force_balance_rows_hold_separately(tr):
    """Digest §9: at trim X_a + 2T cos(mu) = 0 and Z_a - 2T sin(mu) = 0 each on its own (no
    inertial or weight term helps, q = 0 and W = B). X_a is rebuilt here from App. A.2's printed
    C_X1 = -0.4054, C_X2 = 1.0624 at V = 6 m/s, alpha = 1 deg, qbar = 0.5 * 1.225 * 36."""
    a = Airship()
    x = list(tr.x)
    assert max(abs(f) for f in a.forces(x, [*tr.u, 0, 0, 0, 0])) < 1e-9
    xa, za, _ = a.forces(x, [0.0, tr.mu_deg, tr.elevator_deg, 0, 0, 0, 0])  # thrust off: aerodynamics alone
    al = math.radians(1.0)
    assert xa == pytest.approx(
        22.05 * (-0.4054 * math.cos(al) ** 2 + 1.0624 * math.sin(2 * al) * math.sin(al / 2)), rel=1e-6
    )
    mu = math.radians(tr.mu_deg)
    assert xa == pytest.approx(-2 * tr.thrust_n * math.cos(mu), rel=1e-9)
    assert za == pytest.approx(2 * tr.thrust_n * math.sin(mu), rel=1e-9)
    assert za > 0.1  # the tilted thrust really carries some of Z


def test_a_matrix_matches_equation_3_1_to_its_digits(tr):
    A = np.asarray(tr.sys.A)
    assert np.max(np.abs(A - A_PRINTED)) <= 0.5e-4 + 1e-9  # rounding of 4 decimals
    assert abs(A[3, 3] - (-0.5989)) > 0.029  # the printed A(4,4) is a typo
    assert A[1, 3] == pytest.approx(
        SEED_000.virtual_masses()[0] / SEED_000.virtual_masses()[1] * tr.x[0], rel=1e-6
    )  # digest §9: (m_x/m_z) u0


def test_eigenvalues_match_the_printed_modes(tr):
    ev = np.linalg.eigvals(np.asarray(tr.sys.A))
    nonzero = sorted((e for e in ev if abs(e) > 1e-9), key=lambda e: (e.real, e.imag))
    assert len(nonzero) == 4
    pend = [e for e in nonzero if e.imag > 0][0]
    real = sorted(e.real for e in nonzero if abs(e.imag) < 1e-9)
    assert abs(pend.real - (-0.3428)) <= DIGIT4 and abs(pend.imag - 2.3638) <= DIGIT4
    assert abs(real[0] - (-0.2421)) <= DIGIT4 and abs(real[1] - (-0.0163)) <= DIGIT4
    assert sum(1 for e in ev if abs(e) < 1e-9) == 2  # x_e and h integrators


def test_printed_a44_would_move_the_pendulum_pair(tr):
    """Our A with only A(4,4) replaced by the printed -0.5989 loses the printed pendulum pair
    -0.3428 +- 2.3638i: the printed A(4,4) and the printed eigenvalues cannot both be right."""
    A = np.asarray(tr.sys.A).copy()
    A[3, 3] = -0.5989
    pend = max(np.linalg.eigvals(A), key=lambda e: e.imag)
    assert pend.real == pytest.approx(-0.3578, abs=2e-4)  # digest §5.3
    assert abs(pend.real - (-0.3428)) > 100 * DIGIT4


def test_mode_labels_the_eigenvectors_show(tr):
    """Digest §10 item 6: the -0.242 mode is surge (u), the -0.016 mode is the slow w-theta one."""
    A = np.asarray(tr.sys.A)[:4, :4]
    ev, vec = np.linalg.eig(A)
    shape = {round(lam.real, 4): np.abs(v) / np.max(np.abs(v)) for lam, v in zip(ev, vec.T) if abs(lam.imag) < 1e-9}
    assert set(shape) == {-0.2421, -0.0163}  # both real modes are there
    assert np.argmax(shape[-0.2421]) == 0  # u: surge, not "pitch subsidence"
    assert np.argmax(shape[-0.0163]) == 2 and shape[-0.0163][1] > 0.4  # theta with w


def test_elevator_factor_leaves_a_and_doubles_the_elevator_column(tr):
    lit = seed_trim(replace(SEED_000, elevator_surfaces=1))
    assert np.allclose(lit.sys.A, tr.sys.A, atol=1e-7)
    b2, b1 = np.asarray(tr.sys.B)[:, 2], np.asarray(lit.sys.B)[:, 2]
    assert np.allclose(b2, 2 * b1, atol=1e-7)
    assert b1[[0, 1, 3]] == pytest.approx([0.003569, -0.005287, -0.009372], abs=1e-6)  # digest §5.3
    assert np.asarray(tr.sys.B)[:, 0][[0, 1, 3]] == pytest.approx([0.157286, -0.002686, 0.01391], abs=1e-5)


def test_eq_2_41_with_the_mass_gives_the_digests_other_pendulum():
    t = seed_trim(replace(SEED_000, pitch_inertial_uses_mass=True))
    pend = max(np.linalg.eigvals(np.asarray(t.sys.A)), key=lambda e: e.imag)
    assert pend.real == pytest.approx(-0.3463, abs=1e-4) and pend.imag == pytest.approx(2.3634, abs=1e-4)
    assert np.asarray(t.sys.A)[3, 3] == pytest.approx(-0.5759, abs=1e-4)


def test_kinematics_are_the_codes_not_equations_2_61_2_62():
    a = Airship()
    x = trim_state()
    x[2] = math.radians(5.0)  # theta 5 deg, alpha 1 deg: climbing at 4 deg
    d = a.derivatives(0.0, x, [0.0] * 7)
    assert d[4] == pytest.approx(6.0 * math.cos(math.radians(4.0)), rel=1e-12)
    assert d[5] == pytest.approx(6.0 * math.sin(math.radians(4.0)), rel=1e-12)


def test_wind_moving_with_the_airship_removes_the_aerodynamic_forces(tr):
    a = Airship()
    x = list(tr.x)
    # the air moves at the ground velocity (x_e_dot, h_dot) = (6, 0): no airspeed
    still = a.forces(x, [0.0, 0.0, 0.0, 6.0, 0.0, 0.0, 0.0])
    assert still == pytest.approx(
        (-a.mz * x[1] * x[3], a.mx * x[3] * x[0], -SEED_000.cg_below_cv_m * a.weight_n * math.sin(x[2])), abs=1e-9
    )
    # a body-X gust equal to u and body-Z gust equal to w does the same
    assert a.forces(x, [0.0, 0.0, 0.0, 0.0, 0.0, x[0], x[1]]) == pytest.approx(still, abs=1e-9)


def test_headwind_gust_raises_drag_and_tailwind_lowers_it(tr):
    a = Airship()
    u = list(tr.u)
    base = a.forces(list(tr.x), [*u, 0, 0, 0, 0])[0]
    head = a.forces(list(tr.x), [*u, 0, 0, -2.0, 0])[0]
    tail = a.forces(list(tr.x), [*u, 0, 0, 2.0, 0])[0]
    assert head < base - 1.0 and tail > base + 1.0


def test_drag_opposes_motion_when_flying_backwards():
    a = Airship()
    fx = a.forces([-3.0, 0.0, 0.0, 0.0, 0.0, 5.0], [0.0] * 7)[0]
    assert fx > 0.0


def test_accelerometer_reads_gravity_rotated_at_trim_and_at_rest(tr):
    a = Airship()
    f = a.specific_force_frd(list(tr.x), [*tr.u, 0, 0, 0, 0])
    th = tr.x[2]
    assert f == pytest.approx((9.81 * math.sin(th), 0.0, -9.81 * math.cos(th)), abs=1e-9)
    assert a.specific_force_frd([0.0] * 6, [0.0] * 7) == pytest.approx((0.0, 0.0, -9.81), abs=1e-12)


def test_ground_stops_a_descent_but_not_the_along_track_motion():
    a = Airship()
    x = [5.0, 1.0, 0.0, 0.0, 0.0, 0.001]  # sinking at 1 m/s just above the ground
    for k in range(50):
        x = a.step(k * 0.01, x, [0.0] * 7, 0.01)
        assert x[5] >= 0.0
    assert x[5] < 1e-3 and x[0] > 3.0 and abs(x[1]) < 0.05  # sinking stopped, still moving on


def test_rk4_step_matches_a_fine_integration():
    a = Airship()
    x0 = trim_state()
    x0[5] = 20.0
    u = [6.0, 1.6, -5.0, 0, 0, 0, 0]
    coarse = list(x0)
    for k in range(100):
        coarse = a.step(k * 0.02, coarse, u, 0.02)
    fine = list(x0)
    for k in range(2000):
        fine = a.step(k * 0.001, fine, u, 0.001)
    assert np.max(np.abs(np.array(coarse) - np.array(fine))) < 1e-6


def test_actuators_enforce_limits_and_slew_rates_and_hold_on_nan():
    act = AirshipActuators(SEED_000, (4.0, 1.6, 0.0))
    out = act.step((100.0, 1.6, -90.0), 0.1)
    assert out[0] == pytest.approx(4.0 + SEED_000.thrust_rate_nps * 0.1)
    assert out[2] == pytest.approx(-SEED_000.elevator_rate_dps * 0.1)
    for _ in range(100):
        out = act.step((100.0, 500.0, -90.0), 0.1)
    assert out == pytest.approx([SEED_000.thrust_max_n, SEED_000.mu_max_deg, -SEED_000.elevator_max_deg])
    out = act.step((-5.0, math.nan, math.nan), 10.0)
    assert out == pytest.approx([0.0, SEED_000.mu_max_deg, -SEED_000.elevator_max_deg])  # no reverse thrust


def _clamped_reference(value, lo, hi, rate, cmd, dt):
    """The actuator step as min/max clamps (its first form): the oracle for the written-out one."""
    out = list(value)
    for i in range(3):
        c = cmd[i]
        if c != c:
            continue
        c = min(max(c, lo[i]), hi[i])
        lim = rate[i] * dt
        out[i] += min(max(c - out[i], -lim), lim)
    return out


def test_actuator_step_is_bit_for_bit_the_min_max_clamps_signed_zeros_included():
    import random

    rng = random.Random(5)
    act = AirshipActuators(SEED_000, (4.0, 1.6, 0.0))
    specials = [0.0, -0.0, math.nan, 1e-300, -1e-300, 12.0, -25.0, 120.0]
    for n in range(3000):
        cmd = [rng.choice(specials) if rng.random() < 0.2 else rng.uniform(-150.0, 150.0) for _ in range(3)]
        dt = rng.choice([0.01, 0.0, 1e-9, 0.5])
        want = _clamped_reference(act.value, act.lo, act.hi, act.rate, cmd, dt)
        got = act.step(cmd, dt)
        assert [math.copysign(1.0, v) for v in got] == [math.copysign(1.0, v) for v in want]
        assert got == want and act.value == want
        if n % 50 == 0:
            act.reset([rng.choice([0.0, -0.0, 3.0]) for _ in range(3)])


@pytest.fixture
def kern(monkeypatch):
    """plants/common/kernels.py (numba), loaded as the vehicles load it."""
    pytest.importorskip("numba")
    monkeypatch.delenv("MAVSITL_JIT", raising=False)
    from plants.common import compiled

    return compiled.kernel("plants.common.kernels")


def test_compiled_airship_step_is_the_python_step_bit_for_bit_ints_and_ground_included(kern):
    from plants.airship import kernel as airship_kernel
    from plants.airship.model import check_cases

    plant = Airship(SEED_000)
    k = airship_kernel.constants(plant)
    cases = check_cases()
    assert sum(plant.step(*c)[5] == 0.0 for c in cases) > 10  # the ground constraint acts on some
    cases.append((0.0, [0, 0, 0, 0, 0, 5], [3, 10, 0, 0, 0, 0, 0], 0.01))  # a hand-set state of ints
    for t, x, u, dt in cases:
        r = kern.airship_step(k, tuple(x), tuple(u), dt)
        xn = plant.step(t, list(x), u, dt)
        assert list(r[:6]) == xn and r[6:] == plant.specific_force_frd(xn, u)


def test_compiled_specific_force_after_a_step_is_kept_only_for_that_state_and_input(kern):
    plant = Airship(SEED_000)
    fast = kern.AirshipFast(plant)
    x, u = [5.0, 0.1, 0.02, 0.01, 10.0, 8.0], [3.0, 5.0, 1.0, 0.5, 0.1, 0.0, 0.0]
    xn = fast.step(0.0, x, u, 0.01)
    assert xn == plant.step(0.0, x, u, 0.01)
    assert fast.specific_force_frd(xn, u) is fast._last[3]  # kept
    assert fast.specific_force_frd(xn, u) == plant.specific_force_frd(xn, u)
    u2 = list(u)
    u2[3] = 2.0  # the wind changed since the step
    assert fast.specific_force_frd(xn, u2) == plant.specific_force_frd(xn, u2) != fast._last[3]
    xn[0] = 7.0  # the state changed by hand, in place
    assert fast.specific_force_frd(xn, u) == plant.specific_force_frd(xn, u) != fast._last[3]
    assert fast.specific_force_frd(list(fast._last[1]), u) == fast._last[3]  # a copy: computed, same bits
