"""Seed 002 reproductions in paper mode (instantaneous motors, no saturation, signed w^2),
from the plant's own equations. Printed numbers: Tables 4.5, 4.11, 5.1 of the seed; the
digest's checks C-5, C-7, C-14, C-15."""
from __future__ import annotations

import pytest

from autopilot.analysis import seed002 as s2


def test_roll_pid_step_reproduces_c5_within_5_percent():
    r = s2.roll_pid_step()
    assert r.rise90_s == pytest.approx(0.069, rel=0.05)         # seed Table 4.5: 0.069 s
    assert r.overshoot_pct == pytest.approx(11.62, rel=0.05)    # seed: 11.62 %; ours 11.15 %
    # settling: the seed prints 0.3851 s, which C-5 could not reproduce either (0.437 s)
    assert r.settling_s == pytest.approx(0.437, rel=0.05)


def test_z_pid_step_is_within_the_digest_band_of_c7():
    r = s2.z_pid_step()
    assert r.rise90_s == pytest.approx(0.0619, rel=0.25)        # seed 0.0619 s; ours 0.0678 s
    assert r.settling_s == pytest.approx(0.4482, rel=0.25)      # seed 0.4482 s; ours 0.422 s
    # overshoot: seed 17.34 %; the digest's linear model gets 13.1 %, ours 12.8 % (26 % below
    # the seed: no reading of the units reproduces 17 %, see docs/lqr.md)
    assert r.overshoot_pct == pytest.approx(13.1, rel=0.05)


def test_lqr_ga1_overshoots_match_the_seed():
    r = s2.lqr_xyz_step("GA1")
    assert r["x"].overshoot_pct == pytest.approx(10.65, rel=0.05)   # Table 4.11
    assert r["y"].overshoot_pct == pytest.approx(10.70, rel=0.05)
    assert r["z"].overshoot_pct == pytest.approx(4.30, rel=0.05)


def test_c15_ga2_settles_faster_than_the_manual_lqr():
    manual, ga2 = s2.lqr_xyz_step("manual"), s2.lqr_xyz_step("GA2")
    for ax in "xy":
        assert ga2[ax].settling_s < 0.8 * manual[ax].settling_s
        assert ga2[ax].overshoot_pct < manual[ax].overshoot_pct


def test_regression_c15_manual_lqr_overshoot_is_not_the_seeds_zero():
    """The seed reports 0 % x/y overshoot for its manual LQR (Table 4.9). With its printed
    weights on this model, reading (b) of the 13-entry Q gives 9.2 % on x and y; reading (a)
    gives 0 % on x but 9.2 % on y (digest §4.4). Recorded so that a change is noticed."""
    r = s2.lqr_xyz_step("manual")
    assert r["x"].overshoot_pct == pytest.approx(9.19, abs=0.1)
