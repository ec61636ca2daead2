"""Seed 001 §6 re-run: the seed's wind (4 m/s from 15 deg at t = 3 s, turning to 5 deg at
30 s) for the seed's full 600 s (§6 L303), RNG seed 1 (about 5 s of wall time per run). The seed
reports 145 m, 7.7 m and 5.4 m; we check its ordering, config 1 >> config 2 > config 3, with 2
and 3 inside its 10 m circle (seed 1 gives about 1600 / 9.0 / 8.0 m, docs/dora.md)."""

from __future__ import annotations

import pytest

from autopilot.vehicles.dora import study as st


@pytest.fixture(scope="module")
def results():
    d = st.build_design()
    return {c: st.metrics(st.simulate(c, "lqr", 600.0, 1, st.SeedWind(), d)) for c in (1, 2, 3)}


def test_seed_ordering_of_the_three_observer_configurations(results):
    d1, d2, d3 = (results[c].diameter_m for c in (1, 2, 3))
    assert d1 > 5 * d2  # pole placement alone fails (seed: 145 m)
    assert d2 > d3  # the second observer helps (seed: 7.7 > 5.4 m)
    assert d2 < st.ACCEPT_M and d3 < st.ACCEPT_M


def test_altitude_is_held_at_ten_metres(results):
    assert all(results[c].h_err_max_m < 0.5 for c in (2, 3))


def test_the_run_is_deterministic():
    d = st.build_design()
    a = st.simulate(3, "lqr", 20.0, 5, st.SeedWind(), d)
    b = st.simulate(3, "lqr", 20.0, 5, st.SeedWind(), d)
    assert a.x == b.x and a.y == b.y


def test_seed_wind_timeline():
    w = st.SeedWind()
    assert w(2.9) == (0.0, 0.0)
    n, e = w(10.0)
    assert (n * n + e * e) ** 0.5 == pytest.approx(4.0)
    assert n < 0 and e < 0  # blows from the north-north-east
    n2, e2 = w(40.0)
    assert e2 / n2 == pytest.approx(0.0874887, rel=1e-4)  # tan(5 deg)
    assert e / n == pytest.approx(0.2679492, rel=1e-4)  # tan(15 deg)


def test_unknown_scenario_is_refused(capsys, tmp_path):
    assert st.run("nope", 1, str(tmp_path / "x")) == 2
    assert "unknown scenario" in capsys.readouterr().err


def test_track_diameter_is_the_largest_distance_between_two_points():
    assert st.track_diameter([0, 3, 0, 1], [0, 4, 1, 1]) == pytest.approx(5.0)


def test_with_the_seeds_six_state_observers_only_three_beats_two():
    """Without our force states (scenario seed-observers) configuration 3 still beats 2 and
    stays in the circle, but configuration 1 no longer fails: the seed's 145 m is reproduced
    only with the force states (docs/dora.md)."""
    d = st.build_design(st.DoraGains(disturbance=False))
    d1, d2, d3 = (st.metrics(st.simulate(c, "lqr", 120.0, 1, st.SeedWind(), d)).diameter_m for c in (1, 2, 3))
    assert d3 < d2 and d3 < st.ACCEPT_M
    assert d1 < st.ACCEPT_M


def test_the_wander_splits_into_estimation_and_control_error(results):
    """truth - setpoint = (estimate - setpoint) - (estimate - truth), so D(truth) is at most the
    sum of the two diameters; and the GPS error itself stays inside the circle over 600 s
    (seed 1: 7.1 m), so the wander is not forced by the sensor alone (docs/dora.md)."""
    for c in (2, 3):
        m = results[c]
        assert m.diameter_m <= m.est_err_diameter_m + m.ctrl_diameter_m + 1e-9
        assert 3.0 < m.gps_err_diameter_m < st.ACCEPT_M
        assert m.est_err_diameter_m > 0.5 * m.gps_err_diameter_m  # the observer cannot average it away
