"""Seed 003 reproductions (digest §8): every matrix is built from the seed's parameters
(plants/b747/seed.py) and compared with the seed's printed digits. Tolerance: one unit
in the last printed digit unless a test says otherwise (the seed truncates some values and
rounds others, digest §2.4, so half a unit is too tight for the truncated ones)."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.vehicles.b747 import design
from autopilot.vehicles.b747 import study as study
from plants.b747 import seed


def half_unit(printed: str) -> float:
    """Half a unit in the last digit of a number as printed ("0,0043" -> 5e-5)."""
    frac = printed.replace(",", ".").split(".")[1] if "." in printed.replace(",", ".") else ""
    return 0.5 * 10.0 ** -len(frac)


@pytest.fixture(scope="module")
def AB():
    A, B, Bg = seed.lateral_matrices(seed.SEED_003)
    return np.array(A), np.array(B), np.array(Bg)


def test_dynamic_pressure_is_tab3_value():
    assert seed.SEED_003.qbar_pa == pytest.approx(1337.9, abs=0.05)  # Tab.3 "1337,9"


# Eq.21 (L348) as printed. Some entries are truncated, not rounded (digest §2.4), so the
# comparison allows one unit in the last printed digit, in the truncation direction.
PRINTED_A = [
    ["-0,0265", "0", "-1", "0,1144"],
    ["-0,0043", "-0,2585", "0,0580", "0"],
    ["0,00105", "-0,0254", "-0,0631", "0"],
    ["0", "1", "0", "0"],
]
PRINTED_B = [["0", "0,4143"], ["0,076", "0,0115"], ["0,0038", None], ["0", "0"]]  # B32 is the misprint


def test_A_and_B_from_the_parameters_match_eq21(AB):
    A, B, _ = AB
    for M, P in ((A, PRINTED_A), (B, PRINTED_B)):
        for i, row in enumerate(P):
            for j, txt in enumerate(row):
                if txt is None:
                    continue
                v = float(txt.replace(",", "."))
                unit = 2 * half_unit(txt) if "," in txt else 1e-12
                assert abs(M[i, j] - v) <= unit + 1e-12, (i, j, M[i, j], txt)


def test_B32_is_the_appendix_F_value_not_the_printed_minus_0666(AB):
    _, B, _ = AB
    assert B[2, 1] == pytest.approx(-0.0659543, abs=5e-8)  # App. F L1061


def test_gust_matrix_is_minus_A_without_the_kinematic_term(AB):
    A, _, Bg = AB
    assert np.allclose(Bg[1:3, :], -A[1:3, :3])
    assert Bg[0, 0] == pytest.approx(-A[0, 0]) and Bg[0, 2] == 0.0  # Eq.40/41


def test_characteristic_polynomial_eq30(AB):
    A, _, _ = AB
    coeffs_desc = np.poly(A)
    for got, want in zip(coeffs_desc[::-1], seed.SEED_CHARPOLY_ASC):
        assert got == pytest.approx(want, abs=5e-8)


def test_open_loop_poles_section_4_7(AB):
    A, _, _ = AB
    eig = sorted(np.linalg.eigvals(A), key=lambda z: (z.real, z.imag))
    want = sorted(seed.SEED_OPEN_LOOP_POLES, key=lambda z: (complex(z).real, complex(z).imag))
    tols = [1e-5, 1e-5, 1e-6, 1e-6]  # roll, spiral to 5 decimals; Dutch roll to 6
    for got, w, tol in zip(eig, want, tols):
        w = complex(w)
        assert abs(got.real - w.real) <= tol and abs(got.imag - w.imag) <= 1e-5, (got, w)


def test_routh_first_column_tab1(AB):
    a4, a3, a2, a1, a0 = np.poly(AB[0])
    b1 = (a3 * a2 - a4 * a1) / a3
    c1 = (b1 * a1 - a3 * a0) / b1
    assert b1 == pytest.approx(0.023536, abs=1e-6)
    assert c1 == pytest.approx(0.000991, abs=1e-6)
    assert min(a3, b1, c1, a0) > 0  # no sign change


def test_controllability_and_observability_matrices_app_f(AB):
    A, B, _ = AB
    C = design.C_VR
    ctrb = np.hstack([B, A @ B, A @ A @ B, A @ A @ A @ B])
    obsv = np.vstack([C, C @ A, C @ A @ A, C @ A @ A @ A])
    assert np.linalg.matrix_rank(ctrb) == 4 and np.linalg.matrix_rank(obsv) == 4
    # a few printed entries (Eq.137 transposed, Eq.138), 7 decimals
    assert ctrb.T[2, 1] == pytest.approx(-0.0194728, abs=5e-8)
    assert ctrb.T[7, 0] == pytest.approx(-0.000869, abs=5e-7)
    assert obsv[4, 1] == pytest.approx(0.1398647, abs=5e-8)
    assert obsv[6, 1] == pytest.approx(-0.041482, abs=5e-7)


def test_dutch_roll_target_poles_from_wn_and_zeta():
    poles = study.seed_design_poles()
    assert poles[1].real == pytest.approx(-0.35, abs=1e-12)
    assert poles[1].imag == pytest.approx(0.35707, abs=5e-6)  # §5.2 L564


def test_printed_pole_placement_gain_places_the_design_poles(AB):
    A, B, _ = AB
    eig = np.sort_complex(np.linalg.eigvals(A - B @ np.array(seed.SEED_K_PP)))
    want = np.sort_complex(np.array(study.seed_design_poles()))
    assert np.max(np.abs(eig - want)) < 2e-6


def test_python_control_place_gain_places_the_same_poles(AB):
    """Multi-input placement is not unique: our gain differs from Eq.44, the poles agree."""
    A, B, _ = AB
    K = design.place_gain(A, B, study.seed_design_poles())
    eig = np.sort_complex(np.linalg.eigvals(A - B @ K))
    assert np.max(np.abs(eig - np.sort_complex(np.array(study.seed_design_poles())))) < 1e-9
    assert not np.allclose(K, np.array(seed.SEED_K_PP), atol=0.1)


def test_lqr_gain_eq49_to_the_printed_digits(AB):
    A, B, _ = AB
    K = design.lqr_gain(A, B, np.eye(4), 10.0 * np.eye(2))
    assert np.max(np.abs(K - np.array(seed.SEED_K_LQR))) <= 5e-5
    # and the digest's full-precision value, to the 7 digits it quotes
    assert K[0, 1] == pytest.approx(1.1631989, abs=5e-8)
    assert K[1, 2] == pytest.approx(-1.1944308, abs=5e-8)


def test_pole_placement_observer_eq50_poles_are_twice_the_controllers(AB):
    A, _, _ = AB
    C = design.C_VR
    want = np.sort_complex(2 * np.array(study.seed_design_poles()))
    printed = np.sort_complex(np.linalg.eigvals(A - np.array(seed.SEED_KO_PP) @ C))
    assert np.max(np.abs(printed - want)) < 5e-6  # printed Ko (7 digits) vs poles; §5.5 L632
    L = design.observer_place_gain(A, C, list(want))
    ours = np.sort_complex(np.linalg.eigvals(A - L @ C))
    assert np.max(np.abs(ours - want)) < 1e-9


def test_lqr_observer_eq53_to_the_printed_digits(AB):
    A, _, _ = AB
    L = design.observer_lqr_gain(A, design.C_VR, np.diag(seed.SEED_OBS_Q), seed.SEED_OBS_R * np.eye(2))
    printed = np.array(seed.SEED_KO_LQR)
    tol = np.array([[1e-4, 1e-3], [1e-4, 1e-4], [1e-3, 1e-4], [1e-4, 1e-4]])  # "-0,050" has 3 decimals
    assert np.all(np.abs(L - printed) <= tol)
    # observer poles to the left of the LQR controller's (§5.9)
    K = design.lqr_gain(A, seed.lateral_matrices(seed.SEED_003)[1], np.eye(4), 10 * np.eye(2))
    B = np.array(seed.lateral_matrices(seed.SEED_003)[1])
    assert max(np.linalg.eigvals(A - L @ design.C_VR).real) < max(np.linalg.eigvals(A - B @ K).real)


@pytest.fixture(scope="module")
def table2_metrics():
    A, B = study.matrices()
    K = study.gains(A, B)
    resp = {lab: study.linear_free_response(A, B, K[lab], label=lab) for lab in ("PP seed Eq.44", "LQR")}
    return study.table2(resp)


@pytest.mark.parametrize("state", ["v", "p", "r", "phi"])
def test_table2_overshoots(table2_metrics, state):
    """Half a unit of the printed digit, except the LQR r entry, which the seed's own
    inconsistent reading gives as 0.044 for a 0.0457 peak (digest §6): 5 % there."""
    pp, lqr, _, _ = seed.SEED_TABLE2[state]
    assert table2_metrics["PP seed Eq.44"][state].overshoot == pytest.approx(pp, abs=5e-4 if pp < 0.1 else 5e-3)
    tol = 0.05 * lqr if state == "r" else 5e-4
    assert table2_metrics["LQR"][state].overshoot == pytest.approx(lqr, abs=tol)


@pytest.mark.parametrize("state", ["v", "p", "r", "phi"])
def test_table2_settling_times(table2_metrics, state):
    """The seed prints every settling time as a multiple of 5 s, read off its plots with no
    criterion stated: on the 2 % criterion ours are within half that grid, 2.5 s. Two entries
    are not (docs/b747.md): pole-placement r, 50 s printed, 38.4 s here (digest §8 #19), held
    only to be shorter; LQR p, 60 s printed, 53.9 s here (its last 2 % crossing is a slow
    small tail the plot reading rounds up), held within 6.5 s."""
    _, _, pp, lqr = seed.SEED_TABLE2[state]
    got_pp = table2_metrics["PP seed Eq.44"][state].settling_s
    if state == "r":
        assert 30.0 < got_pp < pp
    else:
        assert got_pp == pytest.approx(pp, abs=2.5)
    tol = 6.5 if state == "p" else 2.5
    assert table2_metrics["LQR"][state].settling_s == pytest.approx(lqr, abs=tol)


def test_seed_gain_asks_for_about_2_7_rad_of_rudder_at_t0():
    u0 = -np.array(seed.SEED_K_PP) @ np.array(seed.SEED_TABLE2_X0)
    assert u0[1] == pytest.approx(-2.7306, abs=1e-4)


def test_consistent_model_has_the_unstable_dutch_roll_of_digest_2_6():
    A, _ = study.matrices("consistent")
    eig = np.linalg.eigvals(A)
    dr = max(eig, key=lambda z: z.imag)
    assert dr.real == pytest.approx(0.061463, abs=5e-6) and dr.imag == pytest.approx(0.398383, abs=5e-6)
    assert np.poly(A)[4] == pytest.approx(0.002035, abs=5e-7)
