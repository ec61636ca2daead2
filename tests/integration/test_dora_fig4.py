"""Seed 001's Fig. 4 (true states against configuration 3's estimates) and its 3.3 m "after
the initial wind condition", in the study's loop with the seed's six-state observers (600 s,
seed 1, simulated time). The seed prints no numbers for Fig. 4, only that the Kalman filter
"smooths the reading of the states"; its 3.3 m is printed (§6 L305)."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.vehicles.dora import study as st
from autopilot.vehicles.dora.design import DoraGains

SEED_LATE_M = st.SEED_SETTLED_M[3]  # 3.3 m


@pytest.fixture(scope="module")
def run3():
    return st.simulate(3, "lqr", 600.0, 1, d=st.build_design(DoraGains(disturbance=False)))


def _late_gps_err_diameter(r) -> float:
    late = np.asarray(r.t) >= st.SETTLED_S
    gx, gy, x, y = (np.asarray(v)[late] for v in (r.gx, r.gy, r.x, r.y))
    return st.track_diameter(gx - x, gy - y)


def test_the_kalman_smooths_the_heading_and_the_along_wind_position(run3):
    """Fig. 4's claim where it holds: the heading estimate's error is 4x smaller than the
    compass's and it reads 5x smoother; x reads 3x smoother than the held fix."""
    f = st.fig4(run3)
    assert f["psi"]["est_std"] < 0.5 * f["psi"]["meas_std"]
    assert f["psi"]["est_step"] < 0.5 * f["psi"]["meas_step"]
    assert f["x"]["est_step"] < 0.5 * f["x"]["meas_step"]


def test_the_position_estimate_cannot_average_the_gps_error_away(run3):
    """Where it does not: the position estimate's error follows the GPS's (a 60 s correlated
    error and slow terms the observer cannot tell from motion): its spread is the fix's."""
    f = st.fig4(run3)
    for ax in ("x", "y"):
        assert f[ax]["est_std"] == pytest.approx(f[ax]["meas_std"], rel=0.1)
        assert f[ax]["est_bias"] == pytest.approx(f[ax]["meas_bias"], abs=1.5)


def test_the_seeds_3_3_m_is_below_what_the_gps_error_alone_spans_after_the_transient(run3):
    """Seed 1, 600 s: after 90 s (both wind changes over) the held fix minus truth alone spans
    more than twice the seed's 3.3 m, and the ship follows its estimate, so the late diameter
    does not reach 3.3 m (tolerance: half the seed's figure). Other GPS draws and a shorter
    window do come near it (docs/dora.md: 3 of 32 report seeds at 300 s)."""
    gps_late = _late_gps_err_diameter(run3)
    late = st.metrics(run3).settled_diameter_m
    assert gps_late > 2.0 * SEED_LATE_M
    assert late > SEED_LATE_M + 0.5 * SEED_LATE_M
    assert late == pytest.approx(gps_late, abs=1.5)


def test_regression_fig4_figures(run3):
    """Ours, seed 1 after 90 s: late D 7.51 m (GPS error 7.17 m); heading error std 0.025 rad
    (compass 0.100); surge estimate biased 0.45 m/s (no force state); y fix bias -17.4 m."""
    f = st.fig4(run3)
    assert st.metrics(run3).settled_diameter_m == pytest.approx(7.51, abs=0.1)
    assert _late_gps_err_diameter(run3) == pytest.approx(7.17, abs=0.1)
    assert f["psi"]["est_std"] == pytest.approx(0.0251, abs=0.002)
    assert f["u"]["est_bias"] == pytest.approx(0.451, abs=0.02)
    assert f["y"]["meas_bias"] == pytest.approx(-17.41, abs=0.1)
