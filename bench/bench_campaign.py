#!/usr/bin/env python3
"""Campaign throughput on Dask: one fixed campaign (DORA's 60 s hover in the seed's wind, the
three observers x 8 seeds = 24 runs) on a LocalCluster with 1 and with 2 worker processes.
Prints, for each, the runs per second (cold: a new cluster, its start and the workers' first
imports included; warm: a cluster whose every worker has already flown one case, as in a long
campaign or on a cluster that stays up), their ratios, the mean cost of one run, the
scheduler's overhead per task (empty tasks through the same cluster) and the size of a stored
result row.

Usage: python bench/bench_campaign.py [--workers 1,2] [--seeds 8] [--scenario wind-hover-60s]
The machine's load is printed too: on a shared machine the ratio says more about the other
processes than about Dask.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads, as python -m autopilot does
sys.path.insert(0, os.path.dirname(HERE))

from autopilot.campaign.driver import run_campaign  # noqa: E402
from autopilot.campaign.spec import parse_spec  # noqa: E402

SPEC = """\
[campaign]
name = "bench"
[axes]
plant = ["dora"]
controller = ["obs1", "obs2", "obs3"]
scenario = ["{scenario}"]
seed = "1..{seeds}"
"""


def _noop(x):
    return x


def _local_cluster(workers: int):
    """A LocalCluster as the campaign driver starts one: `workers` processes of one thread."""
    import logging

    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
    )


def scheduler_overhead_s(workers: int, n: int = 400) -> float:
    """Seconds per empty task through a fresh LocalCluster (submit, run, gather)."""
    from distributed import Client

    with _local_cluster(workers) as cl, Client(cl) as c:
        c.gather(c.map(_noop, range(20), pure=False))  # warm
        t = time.perf_counter()
        c.gather(c.map(_noop, range(n), pure=False))
        return (time.perf_counter() - t) / n


def warm_throughput(spec, workers: int) -> float:
    """Runs per second of the spec on a LocalCluster of `workers` processes that have each flown
    the spec's first case before the clock starts."""
    from distributed import Client

    from autopilot.campaign.runner import run_case

    with _local_cluster(workers) as cl, Client(cl) as c, tempfile.TemporaryDirectory() as d:
        c.run(run_case, spec.cases()[0].as_dict())  # every worker imports and flies once
        t0 = time.perf_counter()
        res = run_campaign(spec, d, scheduler=cl.scheduler_address, progress=False, rev=f"bench-{time.time_ns()}")
        total = time.perf_counter() - t0
        assert len(res.rows) == len(spec.cases()) and all(r["status"] == "ok" for r in res.rows)
        return len(res.rows) / total


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--seeds", type=int, default=8)  # 12 runs: the cluster start weighs as much as the runs
    ap.add_argument("--scenario", default="wind-hover-60s")
    args = ap.parse_args()
    spec = parse_spec(SPEC.format(scenario=args.scenario, seeds=args.seeds), "bench.toml")
    n = len(spec.cases())
    print(
        f"campaign: {n} runs of dora {args.scenario}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    results = {}
    for w in (int(x) for x in args.workers.split(",")):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            res = run_campaign(spec, d, workers=w, progress=False, rev=f"bench-{time.time_ns()}")
            total = time.perf_counter() - t0
            rows = res.rows
            assert len(rows) == n and all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
            per_run = sum(r["wall_s"] for r in rows) / n
            row_bytes = os.path.getsize(os.path.join(d, "runs.jsonl")) / n
        results[w] = (n / total, per_run)
        print(
            f"{w} worker(s): {n / total:.3f} runs/s ({total:.1f} s, cluster start included), "
            f"mean run {per_run:.2f} s, row {row_bytes:.0f} bytes as JSON; load {os.getloadavg()[0]:.1f}"
        )
    ws = sorted(results)
    warm = {}
    for w in ws:
        warm[w] = warm_throughput(spec, w)
        print(f"{w} worker(s), warm cluster: {warm[w]:.3f} runs/s; load {os.getloadavg()[0]:.1f}")
    if len(ws) >= 2:
        a, b = ws[0], ws[-1]
        print(f"ratio {b} vs {a} workers, cold: {results[b][0] / results[a][0]:.2f}x, warm: {warm[b] / warm[a]:.2f}x")
        print("  (goal on 2 idle cores: >= 1.8x)")
    ov = scheduler_overhead_s(ws[-1])
    print(f"scheduler overhead: {1e3 * ov:.2f} ms per task ({ws[-1]} workers, empty tasks)")
    print(
        json.dumps(
            {
                "runs_per_s": {str(k): v[0] for k, v in results.items()},
                "warm_runs_per_s": {str(k): v for k, v in warm.items()},
                "mean_run_s": {str(k): v[1] for k, v in results.items()},
                "overhead_s_per_task": ov,
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
