"""CTRL_TYPE 2 with the seed's printed pole-placement gain (Eq.44, B7_PP_GAIN 1) against
python-control's `place` gain (B7_PP_GAIN 0, the default): the same poles, different gains,
and the flights differ the way the gains do."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support import Harness, m

from autopilot.frames import wrap_pi
from autopilot.vehicles.b747 import design
from plants.b747 import seed as seed


def _fly_heading_step(gain: int):
    h = Harness(plant="b747", seed=3, extra_params={"CTRL_TYPE": 2, "B7_OBSERVER": 0, "B7_PP_GAIN": gain})
    h.run(1.0)
    assert h.command(m.MAV_CMD_CONDITION_YAW, 90.0, 0, 1, 0).result == m.MAV_RESULT_ACCEPTED
    peak = {"v": 0.0, "dr": 0.0, "dr_stop_s": 0.0}
    rudder_max = h.c.ctl.u_max[1]

    def track():
        peak["v"] = max(peak["v"], abs(h.v.x[0]))
        dr = abs(h.c.ctl.last_u[1])
        peak["dr"] = max(peak["dr"], dr)
        if dr >= 0.999 * rudder_max:
            peak["dr_stop_s"] += h.c.ctl.dt
        return False

    h.until(track, 150.0)
    return h, peak, rudder_max


@pytest.fixture(scope="module")
def flights():
    return {g: _fly_heading_step(g) for g in (0, 1)}


def test_the_core_copy_of_eq44_is_the_seeds():
    assert np.array_equal(np.array(design.SEED_EQ44_K_PP), np.array(seed.SEED_K_PP))


def test_both_gains_place_the_same_poles_but_differ(flights):
    (h0, _, _), (h1, _, _) = flights[0], flights[1]
    assert np.array_equal(h1.c.ctl.K, np.array(seed.SEED_K_PP))
    A, B = h0.c.ctl.A, h0.c.ctl.B
    p0 = np.sort_complex(np.linalg.eigvals(A - B @ h0.c.ctl.K))
    p1 = np.sort_complex(np.linalg.eigvals(A - B @ h1.c.ctl.K))
    assert p0 == pytest.approx(p1, abs=2e-4)
    assert np.max(np.abs(h0.c.ctl.K - h1.c.ctl.K)) > 1.0


def test_the_printed_gain_flies_on_the_rudder_stop_with_more_sideslip(flights):
    """The gains differ most in the rudder row: the printed gain asks 2.73 rad of rudder per m/s
    of sideslip (place: 0.77) and 7.9 per rad/s of yaw rate against place's -7.2. In a 90 deg
    heading step the printed gain drives the rudder onto its stop and lets three times the
    sideslip; place stays off the stop. Both reach and hold the heading."""
    (h0, f0, rmax), (h1, f1, _) = flights[0], flights[1]
    assert abs(h1.c.ctl.K[1, 0]) > 3 * abs(h0.c.ctl.K[1, 0])
    assert f1["dr"] == pytest.approx(rmax, rel=1e-3) and f1["dr_stop_s"] > 0.5
    assert f0["dr"] < 0.8 * rmax and f0["dr_stop_s"] == 0.0
    assert f1["v"] > 2.0 * f0["v"]
    for h in (h0, h1):
        assert abs(wrap_pi(h.v.x[4] - math.radians(90.0))) < math.radians(3.0)


def test_regression_pp_gain_heading_step_figures(flights):
    """Ours (seed 3): peak sideslip 0.014 / 0.045 m/s, peak rudder 0.272 / 0.436 rad (place / Eq.44)."""
    (_, f0, _), (_, f1, _) = flights[0], flights[1]
    assert (f0["v"], f1["v"]) == pytest.approx((0.0142, 0.0454), abs=2e-3)
    assert (f0["dr"], f1["dr"]) == pytest.approx((0.2716, 0.4363), abs=5e-3)
