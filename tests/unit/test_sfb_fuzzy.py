"""Seed 002's SFB-Fuzzy law (autopilot/control/sfb_fuzzy.py): the fuzzy block against the
seed's sets, tables and tilt singletons (digest C-10, C-11), and the state-feedback K."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.control import sfb_fuzzy as sf
from autopilot.sitl.lqr_models import quad_hover_model
from plants.copter.seed import SEED_002


def test_tilt_singletons_are_the_seeds_1_over_cos_minus_1():
    """C-10: Delta F / H = 0.0038198, 0.0154266, 0.0352762 for 5, 10, 15 deg."""
    got = [sf.tilt_singleton(d) for d in (5.0, 10.0, 15.0)]
    assert got == pytest.approx([0.0038198, 0.0154266, 0.0352762], abs=5e-8)


def test_memberships_at_the_40_cm_step_are_the_digests():
    """C-11: X/Y mu_P+ = 1.0, its neighbours 3.35e-4; Z mu_L+ 0.6065, mu_P+ 0.1353, mu_ML+ 0.00387."""
    mx = sf.memberships(40.0)
    assert mx[4] == pytest.approx(1.0) and mx[3] == pytest.approx(3.35e-4, rel=2e-3)
    assert mx[5] == pytest.approx(3.35e-4, rel=2e-3) and mx[:3].max() < 1e-13
    mz = sf.memberships(40.0, sf.Z_SETS)
    assert (round(mz[4], 4), round(mz[5], 4), round(mz[6], 5)) == (0.1353, 0.6065, 0.00387)  # to the printed digit
    # the outer sets hold at 1 beyond their centres (both signs, both tables)
    assert sf.memberships(-400.0)[0] == 1.0 and sf.memberships(400.0)[6] == 1.0
    assert sf.memberships(-95.0, sf.Z_SETS)[0] == 1.0 and sf.memberships(95.0, sf.Z_SETS)[6] == 1.0


def test_fuzzy_forces_follow_tables_3_4_to_3_6():
    H = 3.0
    assert sf.fuzzy_forces(0.0, 0.0, 0.0, H).tolist() == pytest.approx([H] * 4)
    # x error at the P+ centre: F1 + I5, F3 - I5 (Table 3.4); y at L- : F2 - I10, F4 + I10 (Table 3.5)
    i5, i10 = sf.tilt_singleton(5.0) * H, sf.tilt_singleton(10.0) * H
    F = sf.fuzzy_forces(40.0, 0.0, 0.0, H)
    assert F.tolist() == pytest.approx([H + i5, H, H - i5, H], rel=1e-3)
    F = sf.fuzzy_forces(0.0, -80.0, 0.0, H)
    assert F.tolist() == pytest.approx([H, H - i10, H, H + i10], rel=1e-3)
    # z far below the target (ML+): 1.4 H on every rotor (Table 3.6, magnitudes)
    assert sf.fuzzy_forces(0.0, 0.0, 200.0, H).tolist() == pytest.approx([1.4 * H] * 4)


@pytest.fixture(scope="module")
def law():
    p = SEED_002
    m = quad_hover_model(p)
    return sf.SfbFuzzy(
        m.sys, m.u_trim, 0.15, 1.0, 1.0 / 400, p.mass_kg, p.arm_m, p.ixx_kgm2, p.iyy_kgm2, p.gravity_mps2
    ), m


def test_reference_is_zero_at_zero_error_and_pushes_the_right_way(law):
    sfb, m = law
    assert np.abs(sfb.reference(0.0, 0.0, 0.0)).max() < 1e-12
    B = np.asarray(m.sys.B)
    # too low (positive NED error) climbs; past the target forward pitches up; right of it rolls left
    assert (B @ sfb.reference(0.0, 0.0, 0.4))[5] < 0.0
    dx = B @ sfb.reference(0.4, 0.0, 0.0)
    assert dx[10] > 0.0 and abs(dx[5]) < 1e-9 and abs(dx[9]) < 1e-9
    assert (B @ sfb.reference(0.0, 0.4, 0.0))[9] < 0.0


def test_k_is_a_stabilising_lqr_without_integrators(law):
    sfb, _ = law
    assert sfb.design.Kz.size == 0 and sfb.design.Kx.shape == (4, 12)
    assert np.max(np.abs(sfb.design.poles)) < 1.0
