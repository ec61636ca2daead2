"""Seed 002 reproductions in paper mode (instantaneous motors, no saturation, signed w^2),
from the plant's own equations. Printed numbers: Tables 4.5, 4.11, 5.1 of the seed; the
digest's checks C-5, C-7, C-14, C-15."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.vehicles.copter import study as s2


@pytest.fixture(scope="module")
def roll():
    return s2.roll_pid_step()


@pytest.fixture(scope="module")
def xyz():
    """The seed's simultaneous 0.4 m x/y/z step with its six PIDs (C-7, C-8)."""
    return s2.pid_xyz_step(seconds=5.0)


def test_paper_mode_is_exactly_the_seeds_plant():
    p = s2.PAPER
    assert p.motor_tau_s == 0.0 and p.yaw_moment_uses_arm
    assert p.drag_cda_m2 == 0.0 and p.rot_damping_nms == 0.0


def test_c5_roll_pid_rise_and_overshoot_are_the_seeds(roll):
    # seed Table 4.5: rise 0.069 s, overshoot 11.62 %; 2 % on the rise (0.0014 s, 1.4 ms), 0.05
    # percentage points on the overshoot
    assert roll.rise90_s == pytest.approx(0.069, rel=0.02)
    assert roll.overshoot_pct == pytest.approx(11.62, abs=0.05)


def test_c5_roll_settling_0_3851_s_cannot_come_from_the_printed_gains(roll):
    """Seed: 0.3851 s. The seed's own design model (G1 = kf L/(Ixx s^2), Table 4.1 gains,
    (3-55)-(3-57)) settles at 0.437 s on the +-5 % band, as our full paper-mode simulation
    does: whatever simulated the seed's 0.3851 s was not these gains on this plant. The same
    0.3851 s is printed for roll, pitch, yaw and the manual LQR's x, a sign of a copied cell."""
    lin = s2.attitude_step_linear("roll")
    assert roll.settling_s == pytest.approx(lin.settling_s, abs=0.002)
    assert lin.settling_s > 1.1 * 0.3851


def test_regression_c5_roll_figures(roll):
    assert (roll.rise90_s, roll.overshoot_pct, roll.settling_s) == pytest.approx((0.0683, 11.609, 0.4365), rel=1e-3)
    # the project's earlier paper mode with its assumed drag and damping: 11.15 %
    assert s2.roll_pid_step(params=s2.PAPER_DAMPED).overshoot_pct == pytest.approx(11.15, abs=0.02)


def test_c6_yaw_pid_cannot_give_the_seeds_figures():
    """Seed Table 4.5 yaw: rise 0.1449 s, overshoot 19.05 %, settling 0.3851 s. The printed yaw
    gains on the seed's own design model (G3 = km L/(Izz s^2)) give 0.160 s / 16.3 % / 0.94 s,
    and so does our simulation: the figures are not those of the printed gains."""
    r, lin = s2.yaw_pid_step(), s2.attitude_step_linear("yaw")
    assert (r.rise90_s, r.overshoot_pct, r.settling_s) == pytest.approx(
        (lin.rise90_s, lin.overshoot_pct, lin.settling_s), rel=0.01
    )
    assert r.rise90_s > 1.05 * 0.1449 and r.overshoot_pct < 19.05 - 2.0 and r.settling_s > 2 * 0.3851


def test_regression_c6_yaw_figures():
    r = s2.yaw_pid_step()
    assert (r.rise90_s, r.overshoot_pct, r.settling_s) == pytest.approx((0.1598, 16.294, 0.9442), rel=1e-3)


def test_c7_z_in_the_simultaneous_run_is_the_seeds(xyz):
    """Seed Table 4.5 z: rise 0.0619 s, overshoot 17.34 %, settling 0.4482 s, from the
    simultaneous 40 cm x/y/z run. Tolerances: 5 % on the times, 1 percentage point on the
    overshoot (ours 0.0639 s, 16.4 %, 0.435 s)."""
    z = xyz.steps["z"]
    assert z.rise90_s == pytest.approx(0.0619, rel=0.05)
    assert z.overshoot_pct == pytest.approx(17.34, abs=1.0)
    assert z.settling_s == pytest.approx(0.4482, rel=0.05)


def test_c7_the_tilt_coupling_is_what_lifts_the_z_overshoot(xyz):
    """The z loop alone overshoots 13.1 % (the digest's linear model too); the tilt of up to
    about 19 deg the x/y loops ask for takes vertical thrust and gives the rest."""
    alone = s2.z_pid_step()
    assert alone.overshoot_pct == pytest.approx(13.1, abs=0.1)
    assert xyz.steps["z"].overshoot_pct > alone.overshoot_pct + 2.5
    assert 15.0 < np.degrees(np.abs(xyz.att[:, :2]).max()) < 25.0


def test_c8_xy_pid_rise_and_settling_are_within_15_percent_of_the_seed(xyz):
    """Seed: x rise 0.7690 s, settling 4.1315 s, overshoot 19.06 % (y 0.7659 / 4.1176 / 18.90).
    With our stated wiring (error in cm, D on the measured velocity, y sign flipped) the times
    come within 15 %; the overshoot (13.3 %) does not reach 19 %: the wiring is not the seed's,
    which it never describes (digest C-8)."""
    for ax, rise, settle in (("x", 0.7690, 4.1315), ("y", 0.7659, 4.1176)):
        st = xyz.steps[ax]
        assert st.rise90_s == pytest.approx(rise, rel=0.15)
        assert st.settling_s == pytest.approx(settle, rel=0.15)
        assert st.overshoot_pct < 19.06 - 3.0


def test_regression_c8_xy_figures(xyz):
    x = xyz.steps["x"]
    assert (x.rise90_s, x.overshoot_pct, x.settling_s) == pytest.approx((0.6647, 13.26, 3.556), abs=5e-3)


def test_lqr_ga1_overshoots_match_the_seed():
    r = s2.lqr_xyz_step("GA1")
    assert r["x"].overshoot_pct == pytest.approx(10.65, rel=0.05)  # Table 4.11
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


@pytest.mark.parametrize("name", ["GA1", "GA2"])
def test_no_reading_of_the_seeds_lqr_gives_its_ga_times(name):
    """GA(1)'s overshoots match on the rotor-speed reading but its times do not (x rise 4.29 s
    against 0.4711 s). Every reading the seed leaves open (inputs w, w^2 or (U1, tau); Q
    diagonal or with the text's off-diagonal ones; our metric or MATLAB stepinfo's) was tried:
    none brings x and z within 30 % of the printed rise time with the overshoot within 2 points."""
    seed = s2.SEED_LQR_TABLES[name]
    readings = s2.lqr_readings(name)
    assert len(readings) >= 8  # the readings really were flown
    for key, r in readings.items():
        ok = all(
            r[ax].rise90_s == pytest.approx(seed[ax][0], rel=0.3) and abs(r[ax].overshoot_pct - seed[ax][2]) < 2.0
            for ax in "xz"
        )
        assert not ok, f"{name} reading {key} reproduces the seed: update docs/lqr.md"


def test_manual_lqr_on_force_inputs_with_the_texts_off_diagonal_ones_is_nearest_the_seed():
    """Table 4.9 (manual LQR): x rise 0.3147 s, settling 0.3851 s, 0 % overshoot. With (U1, tau)
    as inputs and Q read literally (ones off the diagonal) x comes within 15 % on both times
    and overshoots 0 %, the seed's claim the rotor-speed reading misses (9.2 %)."""
    r = s2.lqr_readings("manual")[("U", "ones", "ours")]
    assert r["x"].rise90_s == pytest.approx(0.3147, rel=0.15)
    assert r["x"].settling_s == pytest.approx(0.3851, rel=0.15)
    assert r["x"].overshoot_pct == pytest.approx(0.0, abs=0.05)
    assert r["z"].overshoot_pct < 0.18 + 0.1
