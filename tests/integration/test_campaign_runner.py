"""The pure case runner (no Dask) and the result store: the same case gives the same metrics,
a raising case is a failed row, the store keeps finished runs through a torn write."""
from __future__ import annotations

import json
import sys

from autopilot.campaign.runner import run_case
from autopilot.campaign.store import ResultStore

HOVER = {"plant": "dora", "controller": "obs3", "scenario": "wind-hover-20s", "seed": 5, "params": {}}


def test_the_runner_imports_no_dask():
    import subprocess
    code = ("import sys; import autopilot.campaign.runner, autopilot.campaign.spec; "
            "print(any(m == 'dask' or m.startswith(('dask.', 'distributed')) for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "False", out.stderr


def test_one_case_is_a_pure_function_of_itself():
    a = run_case(HOVER)
    run_case({**HOVER, "seed": 6})                        # another case in between changes nothing
    b = run_case(HOVER)
    assert a["status"] == b["status"] == "ok", a["error"]
    assert a["metrics"] == b["metrics"]
    assert set(a["metrics"]) >= {"diameter_m", "max_dist_m", "h_err_max_m"}
    assert 0.0 < a["metrics"]["diameter_m"] < 30.0
    assert a["wall_s"] > 0
    c = run_case({**HOVER, "controller": "obs1"})
    assert c["metrics"]["diameter_m"] != a["metrics"]["diameter_m"]      # the axis reaches the vehicle


def test_a_raising_run_is_a_failed_row_with_its_error():
    r = run_case({**HOVER, "params": {"SIM_WIND_SPD": 99.0}})
    assert r["status"] == "failed"
    assert "SIM_WIND_SPD" in r["error"] and "outside" in r["error"]
    assert r["metrics"] == {}


def test_the_store_survives_a_torn_last_line_and_keys_by_revision(tmp_path):
    st = ResultStore(str(tmp_path))
    base = {"campaign": "c", "spec_hash": "s", "plant": "dora", "controller": "obs3", "scenario": "x",
            "seed": 1, "status": "ok", "error": "", "attempts": 1, "worker": "w", "wall_s": 1.0,
            "diameter_m": float("nan")}
    st.append({**base, "case_hash": "a", "git_rev": "r1"})
    st.append({**base, "case_hash": "b", "git_rev": "r1", "status": "failed"})
    with open(st.jsonl, "a") as f:
        f.write(json.dumps({**base, "case_hash": "c"})[:40])        # the driver killed mid-write
    assert st.done("r1") == {"a", "b"}
    assert st.done("r1", include_failed=False) == {"a"}
    assert st.done("r2") == set()
    st.append({**base, "case_hash": "d", "git_rev": "r1"})          # appending after a torn line
    assert {r["case_hash"] for r in st.rows()} == {"a", "b", "d"}
    rows = st.rows()
    assert rows[0]["diameter_m"] is None                            # NaN stored as null
    path = st.write_parquet(rows)
    import pyarrow.parquet as pq
    t = pq.read_table(path)
    assert t.num_rows == len(rows) and "diameter_m" in t.column_names and "git_rev" in t.column_names
