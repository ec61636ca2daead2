"""Campaigns on real Dask: a `dask scheduler` and two `dask worker` processes on 127.0.0.1 (free
ports, stopped at the end) give the same rows as a LocalCluster and as one worker; a worker
that dies under a run is retried once, then the run is a failed row; SIGTERM to the driver
loses no finished run and the next `campaign run` resumes where it stopped.

The campaign is tiny (DORA's 20 s hover in the seed's wind, a few seeds) to stay cheap."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from autopilot.campaign.driver import run_campaign
from autopilot.campaign.runner import run_case
from autopilot.campaign.spec import parse_spec
from autopilot.sitl.processes import module_argv
from autopilot.sitl.pytest_plugin import free_tcp_port

# no vehicle paced against the wall clock here: safe beside CPU-bound tests
pytestmark = [pytest.mark.e2e, pytest.mark.unpaced]

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TINY = """\
[campaign]
name = "tiny"
[axes]
plant = ["dora"]
controller = ["obs1", "obs3"]
scenario = ["wind-hover-20s"]
seed = "1..2"
"""
REV = "test-rev"


def _dask_cli() -> list[str]:
    exe = os.path.join(os.path.dirname(sys.executable), "dask")
    return [exe] if os.path.exists(exe) else module_argv("dask")


def _stop(procs) -> None:
    for p in procs:
        if p.poll() is None:
            p.terminate()
    deadline = time.monotonic() + 20
    for p in procs:
        try:
            p.wait(max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(5)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A real scheduler and two single-threaded workers, as a user with a cluster runs them.
    The scheduler does not retry a task by itself (allowed-failures 0): the driver's own single
    retry is what is tested."""
    port = free_tcp_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"}
    logs = tmp_path_factory.mktemp("dask")
    procs = [
        subprocess.Popen(
            [*_dask_cli(), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=open(logs / "scheduler.log", "w"),
            cwd=str(logs),
        )
    ]
    try:
        for i in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        *_dask_cli(),
                        "worker",
                        addr,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--host",
                        "127.0.0.1",
                        "--no-dashboard",
                        "--name",
                        f"w{i}",
                    ],
                    env=env,
                    stdout=subprocess.DEVNULL,
                    stderr=open(logs / f"worker{i}.log", "w"),
                    cwd=str(logs),
                )
            )
        from distributed import Client

        with Client(addr, timeout=60) as c:
            c.wait_for_workers(2, timeout=90)
        yield addr
    finally:
        _stop(procs)


def _metrics_by_case(rows):
    skip = {"worker", "wall_s", "attempts"}
    return {r["case_hash"]: {k: v for k, v in r.items() if k not in skip} for r in rows}


def test_an_external_cluster_a_local_cluster_and_one_worker_give_the_same_rows(cluster, tmp_path):
    spec = parse_spec(TINY, "tiny.toml")
    ext = run_campaign(spec, str(tmp_path / "ext"), scheduler=cluster, progress=False, rev=REV)
    local = run_campaign(spec, str(tmp_path / "local"), workers=2, progress=False, rev=REV)
    one = run_campaign(spec, str(tmp_path / "one"), workers=1, progress=False, rev=REV)
    for res in (ext, local, one):
        assert len(res.rows) == 4 and all(r["status"] == "ok" for r in res.rows), res.rows
    assert len({r["worker"] for r in ext.rows}) == 2  # both external workers flew
    a, b, c = (_metrics_by_case(x.rows) for x in (ext, local, one))
    assert a == b == c  # row for row, every metric
    d = [r["diameter_m"] for r in ext.rows]
    assert len(set(d)) == 4 and all(0 < x < 40 for x in d)


def _kill_own_worker_on_seed_2():
    # a real worker death: the worker process exits under the run (seed 2 only)
    return lambda case: os._exit(7) if case["seed"] == 2 else run_case(case)


def test_a_worker_that_dies_is_retried_once_then_the_run_is_a_failed_row(cluster, tmp_path):
    spec = parse_spec(TINY.replace('controller = ["obs1", "obs3"]', 'controller = ["obs3"]'), "tiny.toml")
    res = run_campaign(
        spec, str(tmp_path / "kill"), scheduler=cluster, progress=False, rev=REV, run_fn=_kill_own_worker_on_seed_2()
    )
    by_seed = {r["seed"]: r for r in res.rows}
    # seed 1 flies once, or twice when the scheduler had queued it on the worker that seed 2
    # killed (each worker runs one task at a time, and which one gets it is Dask's choice)
    assert by_seed[1]["status"] == "ok" and by_seed[1]["attempts"] in (1, 2)
    assert by_seed[2]["status"] == "failed" and by_seed[2]["attempts"] == 2
    assert "worker lost twice" in by_seed[2]["error"]
    # the cluster is still usable: its nannies restarted the workers
    from distributed import Client

    with Client(cluster, timeout=30) as c:
        c.wait_for_workers(2, timeout=90)


def test_sigterm_loses_no_finished_run_and_the_next_run_resumes(tmp_path):
    spec_path = tmp_path / "tiny.toml"
    spec_path.write_text(TINY.replace('seed = "1..2"', 'seed = "1..3"'))
    out = tmp_path / "res"
    cmd = module_argv(
        "autopilot",
        "campaign",
        "run",
        str(spec_path),
        "--out",
        str(out),
        "--workers",
        "1",
        "--no-plots",
    )
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    jsonl = out / "runs.jsonl"
    deadline = time.monotonic() + 600  # a cluster start and a 20 s hover, on a loaded machine too
    try:
        while time.monotonic() < deadline and (not jsonl.exists() or not jsonl.read_text().count("\n")):
            time.sleep(0.2)
        assert jsonl.exists(), "no run finished in time"
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(10)
    assert p.returncode == 130, err
    assert "interrupted" in err
    first = [json.loads(ln) for ln in jsonl.read_text().splitlines()]
    assert 1 <= len(first) < 6
    again = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert f"{6 - len(first)} runs now, {len(first)} already stored, 6/6 stored" in again.stderr
    rows = [json.loads(ln) for ln in jsonl.read_text().splitlines()]
    assert len(rows) == 6 and len({r["case_hash"] for r in rows}) == 6
    assert rows[: len(first)] == first  # the stored runs were not redone
    assert (out / "runs.parquet").exists() and (out / "summary.csv").exists()
    assert "diameter_m" in again.stdout  # the printed table
