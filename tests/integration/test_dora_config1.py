"""What in seed 001 could give configuration 1's 145 m (pole-placement observer, "altered for
speed", 12-bit GPS at 1 Hz) with the seed's six-state observers, in the study's own loop
(600 s, seed 1, simulated time). Candidates tried (docs/dora.md, "Configuration 1's 145 m"):
faster poles, and the single-output Ackermann design read as one observer per axis. None gives
145 m without a runaway: faster poles widen the track but level off near 15-18 m; per-axis
Ackermann holds at the default speed and, slowed down, runs away to kilometres."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.vehicles.dora import study as st
from autopilot.vehicles.dora.design import DoraGains, per_axis_ackermann

SEED_CONFIG1_M = st.SEED_DIAMETERS_M[1]  # 145 m, seed §6 L303


def _d1(pole: float = 4.0, acker: float | None = None) -> float:
    d = st.build_design(DoraGains(disturbance=False, obs_pole_rads=pole))
    if acker is not None:
        d = per_axis_ackermann(d, acker)
    return st.metrics(st.simulate(1, "lqr", 600.0, 1, d=d)).diameter_m


@pytest.fixture(scope="module")
def runs() -> dict:
    return {"pp4": _d1(4.0), "pp40": _d1(40.0), "ack4": _d1(acker=4.0), "ack05": _d1(acker=0.5)}


def test_faster_pole_placement_widens_configuration_1_but_not_to_145_m(runs):
    """x10 faster poles more than double the track (GPS steps into the speed estimates) but stay
    a factor of 4 short of the seed's 145 m (tolerance: the seed's own 10 m acceptance circle)."""
    assert runs["pp40"] > 2.0 * runs["pp4"]
    assert runs["pp40"] < SEED_CONFIG1_M / 4.0


def test_per_axis_ackermann_holds_at_the_default_speed_and_runs_away_slowed(runs):
    assert runs["ack4"] < st.ACCEPT_M
    assert runs["ack05"] > 1000.0  # no longer "145 m": lost (the fix clips at +-1024 m)


def test_per_axis_ackermann_places_each_axis_poles():
    d = per_axis_ackermann(st.build_design(DoraGains(disturbance=False)), 4.0)
    assert np.all(np.abs(d.obs_poles) < 1.0)
    for i in range(3):  # the gain is block-diagonal: each output corrects only its own axis
        assert np.count_nonzero(d.L_pp[:, i]) == 2 and d.L_pp[i, i] > 0 and d.L_pp[i + 3, i] != 0


def test_regression_configuration_1_pole_figures(runs):
    """Ours, seed 1: place at -4 rad/s 7.6 m, at -40 rad/s 17.7 m; per-axis Ackermann -4 rad/s 7.2 m."""
    assert runs["pp4"] == pytest.approx(7.6, abs=0.3)
    assert runs["pp40"] == pytest.approx(17.7, abs=0.5)
    assert runs["ack4"] == pytest.approx(7.2, abs=0.3)
