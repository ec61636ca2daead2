"""The seed-study module's interface (`python -m autopilot compare --plant b747`)."""

from __future__ import annotations

import os

import pytest

from autopilot.vehicles.b747 import study as study


def test_unknown_scenario_returns_2_with_a_message(capsys):
    assert study.run("no-such", 0, "x") == 2
    assert "unknown b747 scenario 'no-such'" in capsys.readouterr().err


def _table2_rows(out: str) -> dict[str, list[float]]:
    rows = {}
    for line in out.splitlines():
        parts = line.split()
        if parts and parts[0] in ("v", "p", "r", "phi") and parts.count("/") == 4:
            nums = [float(t) for t in parts[1:] if t != "/"]
            rows[parts[0]] = nums
    return rows


def test_table2_prints_seed_and_ours_side_by_side_and_writes_the_png(tmp_path, capsys):
    """The printed table carries the seed's Table 2 beside ours, and ours is within the seed's
    printed digit (overshoot) and its 5 s plot grid (settling) except the two entries that
    test_b747_seed003 explains."""
    from plants.b747 import seed as seed

    prefix = str(tmp_path / "cmp")
    assert study.DEFAULT_SCENARIO in study.SCENARIOS
    assert study.run("table2", 0, prefix) == 0
    rows = _table2_rows(capsys.readouterr().out)
    assert set(rows) == {"v", "p", "r", "phi"}
    for state, (os_pp_s, os_pp, os_lqr_s, os_lqr, ts_pp_s, ts_pp, ts_lqr_s, ts_lqr) in rows.items():
        want = seed.SEED_TABLE2[state]
        assert (os_pp_s, os_lqr_s, ts_pp_s, ts_lqr_s) == pytest.approx(want, abs=1e-9)
        assert os_pp == pytest.approx(os_pp_s, abs=5e-4 if os_pp_s < 0.1 else 5e-3)
        assert os_lqr == pytest.approx(os_lqr_s, abs=0.05 * os_lqr_s if state == "r" else 5e-4)
        if state != "r":
            assert ts_pp == pytest.approx(ts_pp_s, abs=2.5)
        assert ts_lqr == pytest.approx(ts_lqr_s, abs=6.5 if state == "p" else 2.5)
    assert os.path.getsize(prefix + "-table2.png") > 10000


def test_regression_table2_prints_the_projects_digits(tmp_path, capsys):
    """The project's own digits in the print (v PP overshoot, phi PP settling, the rudder)."""
    assert study.run("table2", 0, str(tmp_path / "cmp")) == 0
    out = capsys.readouterr().out
    assert "0.460 / 0.4602" in out and "115 / 113.5" in out
    assert "dr = -2.731 rad" in out


def test_with_surface_limits_the_seed_gain_sits_on_the_rudder_stop_and_still_recovers():
    import numpy as np

    from plants.b747 import seed

    r = study.limited_free_response(np.array(seed.SEED_K_PP), horizon_s=30.0)
    at_stop = np.mean(np.abs(r.u[:, 1]) >= seed.SEED_003.rudder_max_rad * 0.999) * 30.0
    assert at_stop > 2.0  # the seed's gain asks 2.73 rad of rudder
    assert abs(r.x[-1, 0]) < 0.2  # v has come most of the way back from 1 m/s


def test_the_vehicle_tables_print_the_per_run_functions_metrics(tmp_path, monkeypatch, capsys):
    """_run_heading and _run_mission print what heading_step and circuit return (faked here:
    the whole-vehicle runs are minutes long; the campaign's runs call the real ones)."""
    from autopilot.vehicles.b747 import vehicle_study as st

    cols = ([0.0, 1.0], [0.0, 1.0], [0.0, 1.0], [0.0, 1.0])
    m = {
        "t90_s": 56.25,
        "settle_2deg_s": 67.5,
        "overshoot_deg": 0.5,
        "bank_max_deg": 25.0,
        "da_max_deg": 20.0,
        "dr_max_deg": 4.0,
        "v_max_mps": 0.01,
    }
    monkeypatch.setattr(st, "heading_step", lambda ctrl, seed, extra: ([0.0, 1.0], cols, m))
    st._run_heading(str(tmp_path / "p"), 1)
    out = capsys.readouterr().out
    rows = [ln.split() for ln in out.splitlines() if ln.endswith("0.010")]
    assert len(rows) == len(st.VEHICLE_RUNS) and all(r[-7:-5] == ["56.2", "67.5"] for r in rows), out
    cm = {
        "mission_time_s": 490.0,
        "wp1_closest_m": 24.4,
        "wp2_closest_m": 37.0,
        "bank_max_deg": 25.0,
        "dr_max_deg": 4.0,
        "completed": 1.0,
    }
    monkeypatch.setattr(st, "circuit", lambda ctrl, seed, extra: ([0.0, 1.0], (*cols, [0.0, 1.0], [0.0, 1.0]), cm))
    st._run_mission(str(tmp_path / "p"), 1)
    assert "[24, 37]" in capsys.readouterr().out
    assert (tmp_path / "p-heading-step.png").exists() and (tmp_path / "p-mission.png").exists()
