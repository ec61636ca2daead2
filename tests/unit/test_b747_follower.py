"""Seed 003's open-loop step, reference follower and gust case (autopilot/vehicles/b747/follower_study.py)
against the seed's figures: what is reproduced, and why the rest cannot be."""

from __future__ import annotations

import os

import numpy as np
import pytest

from autopilot.vehicles.b747 import follower_study as fol
from autopilot.vehicles.b747 import study as study
from plants.b747 import seed as seed

K44 = np.array(seed.SEED_K_PP)


def test_the_integrator_is_exact_on_the_closed_loop():
    assert fol.expm_check(K44) < 1e-9


def test_the_seeds_printed_ke_is_not_a_follower():
    """The reason the seed's follower figures cannot be rerun as printed (digest §5.7): its
    K_e = inv(C inv(I - A - B K) B) C with Eq.44 holds v at 23.67 m/s and r at -2.81 rad/s for
    references of 0.2 and 0.03."""
    ss = fol.seed_ke_steady_state(K44)
    assert ss[0] == pytest.approx(23.67, abs=0.01) and ss[2] == pytest.approx(-2.81, abs=0.01)


@pytest.mark.parametrize("label", ["PP seed Eq.44", "LQR"])
def test_the_dc_feedforward_follows_a_constant_reference(label):
    m = fol.constant_metrics(fol.follow(fol.gains()[label], "constant"))
    assert m["v_final"] == pytest.approx(0.2, abs=2e-3) and m["r_final"] == pytest.approx(0.03, abs=1e-3)


def test_the_seeds_8_s_settling_cannot_come_from_the_eq44_poles():
    """Seed: v settles in about 8.4 s, r in 8.2 s. Eq.44 keeps the spiral pole at -0.0346
    (tau 29 s); a follower built on that K settles in about two minutes, whatever its
    feedforward, because a reference step excites the spiral mode."""
    A, B, _ = fol._matrices()
    assert max(np.linalg.eigvals(A - B @ K44).real) == pytest.approx(-0.0346, abs=1e-4)
    m = fol.constant_metrics(fol.follow(K44, "constant"))
    assert m["v_settle_s"] > 10 * fol.SEED_CONSTANT["v_settle_s"]
    assert m["r_settle_s"] > 10 * fol.SEED_CONSTANT["r_settle_s"]


def test_the_roll_gust_raises_the_initial_overshoot_as_the_seed_says():
    """Seed case 3: with p_g = 20 rad/s the initial overshoot is larger (qualitative)."""
    for K in fol.gains().values():
        calm, gust = fol.sine_metrics(fol.follow(K, "sine")), fol.sine_metrics(fol.follow(K, "sine+gust"))
        assert gust["overshoot_pct"] > calm["overshoot_pct"] + 100.0


def test_regression_follower_figures():
    """Ours (docs/b747.md): Eq.44 constant reference v 120.0 s, r 114.6 s, peaks 3.4x / 2.5x;
    sine lag 3.94 s, initial overshoot 79 %; LQR sine lag 1.21 s at 8 % of the amplitude."""
    g = fol.gains()
    c = fol.constant_metrics(fol.follow(g["PP seed Eq.44"], "constant"))
    assert (c["v_settle_s"], c["r_settle_s"]) == pytest.approx((120.0, 114.6), abs=0.2)
    assert (c["v_peak_x"], c["r_peak_x"]) == pytest.approx((3.4, 2.5), abs=0.1)
    s = fol.sine_metrics(fol.follow(g["PP seed Eq.44"], "sine"))
    assert (s["lag_s"], s["overshoot_pct"]) == pytest.approx((3.94, 79.4), abs=0.1)
    sl = fol.sine_metrics(fol.follow(g["LQR"], "sine"))
    assert sl["lag_s"] == pytest.approx(1.21, abs=0.02) and sl["steady_amp"] == pytest.approx(0.0253, abs=1e-3)


def test_regression_open_loop_step_end_values():
    r = fol.open_loop_step()
    assert r.x[-1] == pytest.approx([0.2840, -0.0024, -0.0050, -0.0157], abs=2e-4)
    assert np.all(r.x[r.t <= 4.0] == 0.0)  # nothing moves before the step


@pytest.mark.parametrize("scenario", ["open-loop-step", "follower"])
def test_compare_runs_the_scenarios_and_prints_the_seeds_figures(scenario, tmp_path, capsys):
    prefix = str(tmp_path / "b")
    assert study.run(scenario, 0, prefix) == 0
    out = capsys.readouterr().out
    if scenario == "follower":
        assert "/ 8.4 s" in out and "/ 1.3 s" in out and "23.67" in out
    assert os.path.getsize(f"{prefix}-{scenario}.png") > 5000
