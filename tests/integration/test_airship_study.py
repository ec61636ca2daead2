"""The seed 000 study (seed §4, digest §8): its qualitative findings on our re-run, closed loop
in simulated time, ideal sensors as in the seed. Figures asserted are our own measurements
(docs/airship.md); the seed gives no numbers except "about 40 s" (gentle ramp)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.vehicles.airship import study as st

TRIM_U = 5.99908617


@pytest.fixture(scope="module")
def rows():
    out = {}
    for sc in ("ramp-gentle", "ramp-steep", "gust-x", "gust-z", "gust-xz"):
        for law in ("PID", "LQR", "LQRs") if sc == "ramp-gentle" else ("PID", "LQR"):
            r = st.simulate(sc, law)
            out[(sc, law)] = (r, st.metrics(r))
    return out


@pytest.mark.parametrize(
    "sc,law",
    [(sc, law) for sc in ("ramp-gentle", "ramp-steep", "gust-x", "gust-z", "gust-xz") for law in ("PID", "LQR")]
    + [("ramp-gentle", "LQRs")],
)
def test_both_laws_reach_the_new_equilibrium(rows, sc, law):
    run, m = rows[(sc, law)]
    x = np.asarray(run.x[-250:])  # the last 5 s
    final = st.CLIMB_M if sc in st.RAMPS else 0.0
    assert np.max(np.abs(x[:, 5] - final)) < 0.05
    assert np.max(np.abs(x[:, 0] - TRIM_U)) < 0.05
    assert np.max(np.abs(np.degrees(x[:, 3]))) < 0.1  # q deg/s
    assert not math.isnan(m["settle_s"])


@pytest.mark.parametrize("sc", ["ramp-gentle", "ramp-steep"])
def test_pid_tracks_the_ramp_faster_and_overshoots_more(rows, sc):
    pid, lqr = rows[(sc, "PID")][1], rows[(sc, "LQR")][1]
    assert pid["reach_s"] < lqr["reach_s"]
    assert pid["over_m"] > 1.25 * lqr["over_m"]


def test_steep_ramp_overshoots_more_than_the_gentle_one_under_pid(rows):
    assert rows[("ramp-steep", "PID")][1]["over_m"] > 2.0 * rows[("ramp-gentle", "PID")][1]["over_m"]


@pytest.mark.parametrize("sc", ["ramp-gentle", "ramp-steep"])
def test_lqr_climbs_more_smoothly_than_pid(rows, sc):
    """Seed §4: PID oscillates in the climb and around the final altitude, LQR does not.
    Measured as the peak pitch rate and the count of pitch-rate reversals above 0.5 deg/s."""

    def peak_and_reversals(run):
        q = np.degrees([s[3] for s in run.x])
        big = q[np.abs(q) > 0.5]
        return np.max(np.abs(q)), int(np.sum(np.diff(np.sign(big)) != 0))

    pq, pn = peak_and_reversals(rows[(sc, "PID")][0])
    lq, ln = peak_and_reversals(rows[(sc, "LQR")][0])
    assert lq < 0.5 * pq and ln < pn


def test_lqr_rides_the_horizontal_gust_with_less_altitude_and_elevator_motion(rows):
    pid, lqr = rows[("gust-x", "PID")][1], rows[("gust-x", "LQR")][1]
    assert lqr["dh_max_m"] < 0.6 * pid["dh_max_m"]
    assert lqr["de_pk"] < 0.5 * pid["de_pk"]
    assert pid["dh_max_m"] < 0.1  # centimetres: the seed's "significant" rise is not seen
    assert pid["sat_s"] == 0.0 and lqr["sat_s"] == 0.0  # our actuator limits play no part here


def test_lqr_reaches_the_equilibrium_about_40_s_after_the_pid_first_reaches_the_top(rows):
    """The seed's one timing (§4, gentle ramp; digest R18, "order of magnitude only"): the LQR
    reaches the new equilibrium about 40 s after the PID first reaches 10 m. Tolerance: the
    seed's "about" read as +-25 %, 30-50 s."""
    pid, lqr = rows[("ramp-gentle", "PID")][1], rows[("ramp-gentle", "LQR")][1]
    assert lqr["equil_s"] - pid["reach_s"] == pytest.approx(40.0, rel=0.25)
    assert lqr["equil_s"] > pid["equil_s"] + 15.0


def test_regression_gentle_ramp_timings(rows):
    """The project's own figures (docs/airship.md), not the seed's: the PID reaches 10 m at
    20.1 s, the LQR's equilibrium comes 36.8 s later, its altitude alone settles 21.7 s later."""
    pid, lqr = rows[("ramp-gentle", "PID")][1], rows[("ramp-gentle", "LQR")][1]
    assert pid["reach_s"] == pytest.approx(20.1, abs=0.5)
    assert lqr["equil_s"] - pid["reach_s"] == pytest.approx(36.8, abs=0.5)
    assert lqr["settle_s"] - pid["reach_s"] == pytest.approx(21.7, abs=0.5)


def test_the_slowness_comes_from_the_along_track_station_keeping(rows):
    """The same gains as a pure speed hold (no x_e feedback) settle within ~10 s of the PID."""
    pid, lqrs = rows[("ramp-gentle", "PID")][1], rows[("ramp-gentle", "LQRs")][1]
    assert lqrs["equil_s"] - pid["reach_s"] < 15.0
    assert lqrs["equil_s"] < rows[("ramp-gentle", "LQR")][1]["equil_s"] - 20.0


def test_opposite_elevator_sign_makes_the_seed_pid_diverge():
    """Digest §11 (a): with -de to climb the printed gains fly away from the ramp."""
    r = st.simulate("ramp-gentle", "PID", duration_s=40.0, pid_sign=-1.0)
    assert abs(r.x[-1][5] - st.CLIMB_M) > 20.0


def test_vertical_gust_moves_the_airship_far_more_than_the_horizontal_one(rows):
    for law in ("PID", "LQR"):
        assert rows[("gust-z", law)][1]["dh_max_m"] > 20 * rows[("gust-x", law)][1]["dh_max_m"]


def test_the_seeds_body_x_rise_cannot_come_from_its_equations():
    """Seed §4 (L614): "aumento de altitude expressivo" after the body-X gust, settling in about
    50 s. The seed's own eq. (3.1) couples u into w_dot and q_dot through A(2,1) = 0.0063 and
    A(4,1) = 0.0080, against A(2,2) = -0.1298 and A(4,2) = -1.4074 for w: a gust along X is
    nearly invisible to the vertical and pitch equations, whatever way it enters."""
    f = st.gust_x_finding()
    cx, cz = f["col_x"], f["col_z"]
    # the gust columns are minus the printed u and w columns (their aerodynamic part is all of it)
    assert (cx[1], cx[3]) == pytest.approx((-0.0063, -0.0080), abs=1e-4)
    assert (cz[1], cz[3]) == pytest.approx((0.1298, 1.4074), abs=1e-4)
    # no controller: decimetres along X (either sign), metres along Z
    assert 0.3 < f["open_x"] < 0.6 and 0.3 < f["open_mx"] < 0.6
    assert f["open_z"] > 20 * max(f["open_x"], f["open_mx"])
    # closed loop, every entry the seed leaves open: h never leaves the +-0.2 m band
    assert set(f["closed"]) == {(e, law) for e in st.GUST_ENTRIES for law in ("PID", "LQR")}
    for (entry, law), (dh, settle) in f["closed"].items():
        assert 0.005 < dh < st.BAND_M, (entry, law, dh)
        assert settle == 0.0
    # the rise-then-settle-in-about-50-s the seed describes is what our body-Z gust does under
    # the LQR once the actuator limits (ours, not the seed's) are lifted
    peak, settle = f["z_free_lqr"]
    assert peak > 2.0 and 40.0 < settle < 60.0


def test_gust_entries_differ_and_an_unknown_one_is_refused():
    f = st.gust_x_finding()
    assert len({round(v[0], 4) for v in f["closed"].values()}) == len(f["closed"])
    with pytest.raises(ValueError, match="unknown gust entry"):
        st.simulate("gust-x", "PID", duration_s=1.0, gust_entry="sideways")


def test_run_prints_the_table_and_writes_one_png_per_scenario(tmp_path, capsys):
    prefix = str(tmp_path / "air")
    assert st.run("gust-x", 0, prefix) == 0
    out = capsys.readouterr().out
    assert "gust-x" in out and "PID" in out and "LQRs" in out
    assert "gust-x finding" in out
    assert (tmp_path / "air-gust-x.png").stat().st_size > 10_000


def test_regression_gust_x_finding_prints_the_kinematic_entrys_figure(capsys, tmp_path):
    """The project's own number for the kinematic gust entry under the LQR (no seed figure)."""
    assert st.run("gust-x", 0, str(tmp_path / "air")) == 0
    assert "entry kinematic     LQR : max|dh| 0.075 m" in capsys.readouterr().out


def test_vehicle_scenario_flies_the_ramp_on_the_whole_stack():
    """The same gentle ramp on sensors, estimator and flight stack (LOITER, streamed targets)."""
    r = st.simulate_vehicle("vehicle-ramp-gentle", "PID", seed=2, duration_s=45.0)
    m = st.metrics(r)
    ideal = st.metrics(st.simulate("ramp-gentle", "PID"))
    # the whole stack flies the same ramp as the ideal-sensor study: same arrival, overshoot of
    # the same size, settled within the run
    assert m["reach_s"] == pytest.approx(ideal["reach_s"], abs=1.0)
    assert m["over_m"] == pytest.approx(ideal["over_m"], rel=0.6)
    assert m["settle_s"] < 35.0


def test_regression_vehicle_ramp_figures():
    """The project's own figures for the whole-stack ramp (seed 2), docs/airship.md."""
    m = st.metrics(st.simulate_vehicle("vehicle-ramp-gentle", "PID", seed=2, duration_s=45.0))
    assert m["reach_s"] == pytest.approx(20.1, abs=1.0)
    assert 0.4 < m["over_m"] < 1.3


def test_run_refuses_an_unknown_scenario(tmp_path, capsys):
    assert st.run("loop-the-loop", 0, str(tmp_path / "x")) == 2
    assert "unknown airship scenario" in capsys.readouterr().err


def test_the_40_s_figure_with_and_without_the_actuator_limits():
    """The seed has no actuator limits. Without ours (thrust 0..12 N with its rate, elevator
    +-limits) the LQR reaches the equilibrium 40.9 s after the PID first reaches 10 m, the
    seed's "about 40 s" within 2.5 %; with them 36.8 s, and it spends 20.6 s on a limit."""
    f = st.forty_second_figure()
    free, lim = f["unlimited"], f["limited"]
    assert free["lqr_equil_after_s"] == pytest.approx(40.0, rel=0.05)
    assert free["lqr_sat_s"] == 0.0 and free["lqr_T_min"] < 0.0 and free["lqr_T_max"] > 12.0
    assert lim["lqr_sat_s"] > 15.0
    assert lim["lqr_equil_after_s"] < free["lqr_equil_after_s"]


def test_regression_the_40_s_figures():
    f = st.forty_second_figure()
    assert f["limited"]["lqr_equil_after_s"] == pytest.approx(36.82, abs=0.05)
    assert f["unlimited"]["lqr_equil_after_s"] == pytest.approx(40.92, abs=0.05)
    assert f["limited"]["lqr_sat_s"] == pytest.approx(20.64, abs=0.05)


def test_the_force_injection_gust_entry_leaves_the_body_x_finding_standing():
    """The gust value read as a force (N) on body X/Z: still centimetres along X, decimetres
    along Z under both laws (the X gust never leaves the band)."""
    for law in ("PID", "LQR"):
        mx = st.metrics(st.simulate("gust-x", law, duration_s=60.0, gust_entry="force"))
        mz = st.metrics(st.simulate("gust-z", law, duration_s=60.0, gust_entry="force"))
        assert 0.005 < mx["dh_max_m"] < st.BAND_M and mx["settle_s"] == 0.0
        assert mz["dh_max_m"] > 5 * mx["dh_max_m"]
