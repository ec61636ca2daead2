"""Seed 003 §5.7 (Fig.16): "the LQR observer's errors have smaller overshoot and converge
faster than the pole-placement observer's, except for r". Both observers as the seed gives
them (Eq.50 printed, Eq.53 from its weights), error from e(0) = [1, 0, 0, 0]."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.vehicles.b747 import study as study

STATES = ("v", "p", "r", "phi")


@pytest.fixture(scope="module")
def errors():
    resp = study.observer_error_responses()
    return resp["observer PP Eq.50"], resp["observer LQR Eq.53"], study.table2(resp)


def test_lqr_observer_beats_pole_placement_except_for_r(errors):
    pp, lqr, m = errors
    mpp, mlqr = m["observer PP Eq.50"], m["observer LQR Eq.53"]
    dt = pp.t[1] - pp.t[0]
    for i, s in enumerate(STATES):
        # smaller overshoot and smaller integrated error on every state
        assert mlqr[s].overshoot < 0.5 * mpp[s].overshoot, s
        assert np.abs(lqr.x[:, i]).sum() * dt < np.abs(pp.x[:, i]).sum() * dt, s
    # faster where the seed says so: p; and r is the exception, its LQR error takes 4x as long
    assert mlqr["p"].settling_s < mpp["p"].settling_s
    assert mlqr["r"].settling_s > 4.0 * mpp["r"].settling_s


def test_regression_observer_error_settling(errors):
    """Ours on the 2 %-of-own-peak criterion (docs/b747.md): PP 6.9 / 25.9 / 7.0 / 6.4 s, LQR
    8.4 / 14.3 / 32.6 / 11.9 s for v, p, r, phi: v and phi also settle later under the LQR
    observer on this criterion, which the seed does not say."""
    _, _, m = errors
    got_pp = [m["observer PP Eq.50"][s].settling_s for s in STATES]
    got_lqr = [m["observer LQR Eq.53"][s].settling_s for s in STATES]
    assert got_pp == pytest.approx([6.9, 25.9, 7.0, 6.4], abs=0.1)
    assert got_lqr == pytest.approx([8.4, 14.3, 32.6, 11.9], abs=0.1)
