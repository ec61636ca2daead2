"""The pure case runner (no Dask) and the result store: the same case gives the same metrics,
a raising case is a failed row, the store keeps finished runs through a torn write."""

from __future__ import annotations

import json
import sys

from autopilot.campaign.runner import run_case
from autopilot.campaign.store import ResultStore
from autopilot.sitl.processes import module_argv, run_captured

HOVER = {"plant": "dora", "controller": "obs3", "scenario": "wind-hover-20s", "seed": 5, "params": {}}


def test_the_runner_imports_no_dask():

    code = (
        "import sys; import autopilot.campaign.runner, autopilot.campaign.spec; "
        "print(any(m == 'dask' or m.startswith(('dask.', 'distributed')) for m in sys.modules))"
    )
    out = run_captured([sys.executable, "-c", code], timeout=120)
    assert out.stdout.strip() == "False", out.stderr


def test_one_case_is_a_pure_function_of_itself():
    a = run_case(HOVER)
    run_case({**HOVER, "seed": 6})  # another case in between changes nothing
    b = run_case(HOVER)
    assert a["status"] == b["status"] == "ok", a["error"]
    assert a["metrics"] == b["metrics"]
    assert set(a["metrics"]) >= {"diameter_m", "max_dist_m", "h_err_max_m"}
    assert 0.0 < a["metrics"]["diameter_m"] < 30.0
    assert a["wall_s"] > 0
    c = run_case({**HOVER, "controller": "obs1"})
    assert c["metrics"]["diameter_m"] != a["metrics"]["diameter_m"]  # the axis reaches the vehicle


def test_a_raising_run_is_a_failed_row_with_its_error():
    r = run_case({**HOVER, "params": {"SIM_WIND_SPD": 99.0}})
    assert r["status"] == "failed"
    assert "SIM_WIND_SPD" in r["error"] and "outside" in r["error"]
    assert r["metrics"] == {}


def test_the_store_survives_a_torn_last_line_and_keys_by_revision(tmp_path):
    st = ResultStore(str(tmp_path))
    base = {
        "campaign": "c",
        "spec_hash": "s",
        "plant": "dora",
        "controller": "obs3",
        "scenario": "x",
        "seed": 1,
        "status": "ok",
        "error": "",
        "attempts": 1,
        "worker": "w",
        "wall_s": 1.0,
        "diameter_m": float("nan"),
    }
    st.append({**base, "case_hash": "a", "git_rev": "r1"})
    st.append({**base, "case_hash": "b", "git_rev": "r1", "status": "failed"})
    with open(st.jsonl, "a") as f:
        f.write(json.dumps({**base, "case_hash": "c"})[:40])  # the driver killed mid-write
    assert st.done("r1") == {"a", "b"}
    assert st.done("r1", include_failed=False) == {"a"}
    assert st.done("r2") == set()
    st.append({**base, "case_hash": "d", "git_rev": "r1"})  # appending after a torn line
    assert {r["case_hash"] for r in st.rows()} == {"a", "b", "d"}
    rows = st.rows()
    assert rows[0]["diameter_m"] is None  # NaN stored as null
    path = st.write_parquet(rows)
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    assert t.num_rows == len(rows) and "diameter_m" in t.column_names and "git_rev" in t.column_names


def _cli(*args, cwd=None):

    return run_captured(module_argv("autopilot", "campaign", *args), cwd=cwd, timeout=180)


def test_the_cli_refuses_a_bad_spec_before_anything_runs(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[axes]\nplant = ["dora"]\nscenario = ["wind-hover"]\nSIM_WIND_SPD = [0, 99]\n')
    r = _cli("run", str(bad), "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    assert f"{bad}:4: SIM_WIND_SPD: 99 outside its range [0, 15] m/s" in r.stderr
    assert not (tmp_path / "out").exists()


def test_show_and_compare_read_campaign_directories(tmp_path):
    def fill(d, values):
        st = ResultStore(str(d))
        for seed, v in enumerate(values):
            st.append(
                {
                    "campaign": "c",
                    "spec_hash": "s",
                    "case_hash": f"k{seed}",
                    "git_rev": "r",
                    "plant": "dora",
                    "controller": "obs3",
                    "scenario": "wind-hover",
                    "seed": seed,
                    "status": "ok",
                    "error": "",
                    "attempts": 1,
                    "worker": "w",
                    "wall_s": 1.0,
                    "diameter_m": v,
                }
            )

    fill(tmp_path / "a", [5.0, 5.5, 6.0, 5.2])
    fill(tmp_path / "b", [5.1, 5.4, 6.1, 5.3])
    fill(tmp_path / "c", [9.0, 9.5, 10.0, 9.2])
    show = _cli("show", str(tmp_path / "a"))
    assert show.returncode == 0 and "dora obs3 wind-hover" in show.stdout and "diameter_m" in show.stdout
    same = _cli("compare", str(tmp_path / "a"), str(tmp_path / "b"))
    assert same.returncode == 0 and "0 of 1 cell metrics moved" in same.stdout
    moved = _cli("compare", str(tmp_path / "a"), str(tmp_path / "c"))
    assert moved.returncode == 1 and "1 of 1 cell metrics moved" in moved.stdout and "+4" in moved.stdout
    missing = _cli("show", str(tmp_path / "nowhere"))
    assert missing.returncode == 2 and "not a campaign directory" in missing.stderr


def test_a_one_axis_scenarios_iae_is_a_metric_not_an_axis():
    # stop 21: the full quad_seed002 campaign summarised its altitude-ramp cells one run each,
    # because the bare IAE / ISE columns (upper case) were taken for parameter axes
    from autopilot.campaign import report

    case = {"plant": "quadcopter", "controller": "pid", "scenario": "altitude-ramp", "params": {}}
    rows = []
    for seed in (1, 2):
        r = run_case({**case, "seed": seed})
        assert r["status"] == "ok", r["error"]
        assert {"iae", "ise"} <= set(r["metrics"]) and not any(k.isupper() for k in r["metrics"])
        rows.append({"plant": "quadcopter", "controller": "pid", "scenario": "altitude-ramp", "seed": seed,
                     "status": "ok", **r["metrics"]})  # fmt: skip
    assert report.cell_axes(rows) == ["plant", "controller", "scenario"]
    _axes, cells = report.summarise(rows)
    assert {c["count"] for c in cells if c["metric"] == "iae"} == {2}


def test_a_mission_that_cannot_progress_ends_soon_as_a_failed_row_with_its_reason():
    # at WPNAV_SPEED 20 cm/s the copter cannot close 1 m on the first corner in 3 s
    case = {
        "plant": "quadcopter",
        "controller": "pid",
        "scenario": "missions/quad_box_30m.waypoints",
        "seed": 1,
        "params": {"WPNAV_SPEED": 20.0},
        "limits": {"no_progress_s": 3.0},
    }
    r = run_case(case)
    assert r["status"] == "failed"
    assert r["error"].startswith("FlightEnded: no progress towards item 2 for 3 s"), r["error"]
    m = r["metrics"]  # the part flown is kept
    assert m["items_reached"] == 1.0 and m["success"] == 0.0
    assert m["mission_time_s"] < 10.0
    r = run_case({**case, "limits": {"time_limit_s": 4.0, "no_progress_s": 60.0}})
    assert r["error"].startswith("FlightEnded: mission time limit 4 s reached at item 2"), r["error"]
    assert 4.0 <= r["metrics"]["mission_time_s"] < 4.2
