"""The LQR's reference feed-forward for a shaped climb (autopilot/vehicles/airship/climb_ff.py):
consistent with the seed's linear model and, to first order, with the nonlinear plant; used
only when the reference is shaped, so the seed's own LQR (raw ramps) is unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.sitl.airship_model import seed_trim
from autopilot.vehicles.airship.laws import ActuatorLimits, LongState, LongTarget, SeedLqrLaw, TrimPoint
from plants.airship.model import Airship
from plants.airship.seed import SEED_000

LIMITS = ActuatorLimits(0.0, 12.0, 25.0)  # the vehicle's (ASHIP_THR_MAX, ASHIP_ELEV_MAX)


@pytest.fixture(scope="module")
def tr():
    return seed_trim()


@pytest.fixture
def law(tr):
    return SeedLqrLaw(tr.sys, TrimPoint(tr.x, tr.thrust_n, tr.mu_deg, tr.elevator_deg), LIMITS, 0.02)


def test_the_feed_forward_is_a_steady_climb_of_the_seeds_linear_model(law):
    A, B = np.asarray(law.model.A), np.asarray(law.model.B)
    ff = law.climb_ff()
    xdot = A @ ff.nx + B @ ff.nu
    assert xdot[[0, 1, 2, 3]] == pytest.approx([0.0] * 4, abs=1e-12)
    assert xdot[5] == pytest.approx(1.0, abs=1e-12)  # h_dot per m/s of climb
    assert ff.nx[0] == 0.0 and ff.nx[3] == 0.0  # the speed is held, no pitch rate
    # nose up about 8.7 deg and elevator about 1.1 deg per m/s; thrust almost unchanged (W = B)
    assert math.degrees(ff.nx[2]) == pytest.approx(8.668, abs=0.01)
    assert ff.nu[1] == pytest.approx(1.132, abs=0.01)
    assert abs(ff.nu[0]) < 0.01
    assert ff.ax[3] == ff.nx[2]  # q_ref = N_theta * accel moves theta_ref with the climb rate


@pytest.mark.parametrize("climb", [0.5, 1.0])
def test_the_feed_forward_nearly_trims_the_nonlinear_plant(tr, law, climb):
    """The reference the LQR is handed for a steady climb is close to a steady climb of the
    plant itself: rates a few hundredths of what the level reference leaves at that climb."""
    plant = Airship(SEED_000)
    dx, du = law.climb_ff().reference(climb, 0.0)
    x = [a + b for a, b in zip(tr.x, dx)]
    u = [tr.thrust_n + du[0], tr.mu_deg, tr.elevator_deg + du[1], 0.0, 0.0, 0.0, 0.0]
    d = plant.derivatives(0.0, x, u)
    assert d[5] == pytest.approx(climb, rel=0.03)
    assert max(abs(d[0]), abs(d[1]), abs(d[3])) < 0.02 * climb
    # the level reference of the seed's LQR at the same climb rate: theta at trim, far from steady
    lvl = plant.derivatives(0.0, [tr.x[0], tr.x[1] - climb, *tr.x[2:]], list(tr.u) + [0.0] * 4)
    assert abs(lvl[3]) > 50 * max(abs(d[0]), abs(d[1]), abs(d[3]))


def test_on_the_feed_forward_trajectory_the_law_asks_only_the_feed_forward(tr, law):
    dx, du = law.climb_ff().reference(0.8, 0.0)
    x = np.array(tr.x) + dx
    x[5] = 4.0
    s = LongState(*x)
    c = law.update(s, LongTarget(tr.x[0], 4.0, 0.4, shaped=(0.8, 0.0)), tr.mu_deg, 0.02)
    assert c.thrust_n == pytest.approx(tr.thrust_n + du[0], abs=1e-9)
    assert c.elevator_deg == pytest.approx(tr.elevator_deg + du[1], abs=1e-9)


def test_a_raw_reference_is_flown_as_the_seeds_lqr(tr, law):
    """No `shaped` (the seed's ramps): the command is the seed's u_trim - K (x - x_ref), bit
    for bit the same as with the feed-forward turned off."""
    other = SeedLqrLaw(tr.sys, TrimPoint(tr.x, tr.thrust_n, tr.mu_deg, tr.elevator_deg), LIMITS, 0.02)
    other.ref_ff = False
    for k in range(50):
        s = LongState(tr.x[0] + 0.01 * k, tr.x[1], tr.x[2] + 0.001 * k, 0.0, 6.0 * 0.02 * k, 0.02 * k)
        tgt = LongTarget(tr.x[0], 0.5 + 0.02 * k, 1.0)
        assert law.update(s, tgt, tr.mu_deg, 0.02) == other.update(s, tgt, tr.mu_deg, 0.02)

    # turned off, a shaped target is flown as a raw one; on, the feed-forward changes it
    def fresh(ref_ff: bool) -> SeedLqrLaw:
        x = SeedLqrLaw(tr.sys, TrimPoint(tr.x, tr.thrust_n, tr.mu_deg, tr.elevator_deg), LIMITS, 0.02)
        x.ref_ff = ref_ff
        return x

    s = LongState(*tr.x)
    shaped = LongTarget(tr.x[0], 0.01, 0.5, shaped=(0.1, 0.0))
    raw = LongTarget(tr.x[0], 0.01, 0.5)
    assert fresh(False).update(s, shaped, tr.mu_deg, 0.02) == fresh(False).update(s, raw, tr.mu_deg, 0.02)
    on = fresh(True).update(s, shaped, tr.mu_deg, 0.02)
    assert on.elevator_deg != fresh(False).update(s, raw, tr.mu_deg, 0.02).elevator_deg


def test_the_along_track_error_is_held_while_the_thrust_is_on_a_limit(tr, law):
    """Anti-windup of the x_e 'integrator' (a shaped reference only): while the thrust is
    saturated the virtual point moves with the airship, so the error does not grow."""
    tgt = LongTarget(tr.x[0], 5.0, 0.0, shaped=(0.0, 0.0))
    x = list(tr.x)
    law.update(LongState(*x), tgt, tr.mu_deg, 0.02)  # the point starts here
    errs = []
    for k in range(1, 40):
        x[4] = 9.0 * 0.02 * k  # flying fast along the track
        c = law.update(LongState(*x), tgt, tr.mu_deg, 0.02)  # 5 m below the target: full thrust
        assert c.thrust_n == LIMITS.thrust_max_n
        errs.append(x[4] - law.xe_ref)
    assert max(errs) - min(errs) < 1e-9
    # the seed's reading (raw target): the error grows with the speed difference
    law.reset()
    raw = LongTarget(tr.x[0], 5.0, 0.0)
    law.update(LongState(*tr.x), raw, tr.mu_deg, 0.02)
    x[4] = 9.0 * 0.02 * 39
    law.update(LongState(*x), raw, tr.mu_deg, 0.02)
    assert x[4] - law.xe_ref > 6.0


def test_the_jerk_limit_keeps_the_references_pitching_within_the_thrust(law):
    """N_theta * jerk * (pitch per N) = 40 % of the smaller thrust margin about trim
    (4.47 N above 0 N, against 7.53 N below 12 N): about 0.164 m/s^3."""
    j = law.shaped_jerk_max()
    B = np.asarray(law.model.B)
    assert j * law.climb_ff().nx[2] == pytest.approx(0.4 * law.trim.thrust_n * B[3, 0], rel=1e-12)
    assert j == pytest.approx(0.164, abs=0.002)
