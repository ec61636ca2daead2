"""The Dask driver: submits every case not yet stored to a Dask cluster and stores each run as
it finishes.

- Default: a `distributed.LocalCluster` with one single-threaded worker process per core
  (`workers=N` sets the count). `scheduler="tcp://HOST:8786"` submits to an existing cluster
  (`dask scheduler` and `dask worker` processes started by the user) instead.
- A run that raises is a failed row (the runner catches it). A worker that dies under a run
  (the task ends in KilledWorker or a lost connection) is resubmitted once; the second loss is
  a failed row. The LocalCluster's scheduler is told not to retry by itself
  (`distributed.scheduler.allowed-failures = 0`) so that "once" is exact; an existing cluster's
  own setting applies before ours.
- Ctrl-C and SIGTERM stop the campaign: finished runs are already stored (fsynced per run),
  futures are cancelled, the cluster is closed, and the next `campaign run` resumes."""

from __future__ import annotations

import os
import signal
import sys
import time
from dataclasses import dataclass

from autopilot.campaign.runner import run_case
from autopilot.campaign.spec import Case, Spec
from autopilot.campaign.store import ResultStore, git_revision

MAX_ATTEMPTS = 2  # the first try and one retry after a worker died


class Progress:
    """runs done / total, failures, rate and time left on one line of stderr; quiet when the
    stream is not a TTY (CI logs, pipes)."""

    def __init__(self, total: int, already: int, stream=None, enabled: bool | None = None) -> None:
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.done, self.failed = total, already, 0
        self.start_done = already
        self.t0 = time.monotonic()

    def update(self, ok: bool) -> None:
        self.done += 1
        self.failed += 0 if ok else 1
        if not self.enabled:
            return
        el = time.monotonic() - self.t0
        new = self.done - self.start_done
        rate = new / el if el > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 24
        fill = int(width * self.done / max(1, self.total))
        self.stream.write(
            f"\r[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} runs, "
            f"{self.failed} failed, {rate:.2f} runs/s, {left:.0f} s left   "
        )
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


@dataclass
class Outcome:
    rows: list[dict]  # every row of the spec's cases at this revision
    ran: int  # runs finished in this call
    skipped: int  # already stored
    interrupted: bool
    git_rev: str
    wall_s: float


def make_row(spec: Spec, case: Case, rev: str, result: dict, attempts: int) -> dict:
    row = {
        "campaign": spec.name,
        "spec_hash": spec.text_hash,
        "case_hash": case.key,
        "git_rev": rev,
        "plant": case.plant,
        "controller": case.controller,
        "scenario": case.scenario,
        "seed": case.seed,
    }
    row.update(dict(case.params))
    row.update(
        status=result["status"],
        error=result["error"],
        attempts=attempts,
        worker=result.get("worker", ""),
        wall_s=result.get("wall_s"),
    )
    row.update(result.get("metrics", {}))
    return row


class _Stop(Exception):
    pass


def _raise_stop(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def run_campaign(
    spec: Spec,
    out_dir: str,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress: bool | None = None,
    rev: str | None = None,
    run_fn=run_case,
) -> Outcome:
    """Run the spec's cases not yet in `out_dir` for this code revision. Returns every row of the
    spec at this revision (stored earlier or now). `run_fn` is what a worker calls on the case
    dict (run_case; tests pass one that kills its worker)."""
    t_start = time.monotonic()
    rev = rev or git_revision()
    store = ResultStore(out_dir)
    cases = spec.cases()
    done = store.done(rev, include_failed=not retry_failed)
    todo = [c for c in cases if c.key not in done]
    bar = Progress(len(cases), len(cases) - len(todo), enabled=progress)
    ran = 0
    interrupted = False
    old_term = signal.signal(signal.SIGTERM, _raise_stop) if _main_thread() else None
    try:
        if todo:
            ran = _run_on_dask(spec, todo, rev, store, bar, workers, scheduler, run_fn)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
    keys = {c.key for c in cases}
    rows = [r for r in store.rows() if r["git_rev"] == rev and r["case_hash"] in keys]
    order = {c.key: i for i, c in enumerate(cases)}
    rows.sort(key=lambda r: order[r["case_hash"]])
    return Outcome(rows, ran, len(cases) - len(todo), interrupted, rev, time.monotonic() - t_start)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _run_on_dask(
    spec: Spec,
    todo: list[Case],
    rev: str,
    store: ResultStore,
    bar: Progress,
    workers: int | None,
    scheduler: str | None,
    run_fn,
) -> int:
    import logging

    import dask
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    with dask.config.set({"distributed.scheduler.allowed-failures": 0, "distributed.worker.daemon": False}):
        if scheduler:
            client = Client(scheduler, timeout=30)
        else:
            n = workers or os.cpu_count() or 1
            cluster = LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
            )
            client = Client(cluster)
    ran = 0
    try:
        import uuid

        session = uuid.uuid4().hex[:8]  # task keys unique to this driver, on a shared scheduler too
        attempts: dict[str, int] = {}
        by_future = {}

        def submit(case: Case):
            attempts[case.key] = attempts.get(case.key, 0) + 1
            fut = client.submit(
                run_fn, case.as_dict(), key=f"case-{case.key}-{session}-try{attempts[case.key]}", pure=False
            )
            by_future[fut.key] = case
            return fut

        ac = as_completed([submit(c) for c in todo])
        for fut in ac:
            case = by_future.pop(fut.key)
            try:
                result = fut.result()
            except Exception as exc:  # the worker died (KilledWorker) or the link broke
                if attempts[case.key] < MAX_ATTEMPTS:
                    ac.add(submit(case))
                    continue
                result = {
                    "status": "failed",
                    "error": f"worker lost twice: {type(exc).__name__}: {exc}",
                    "wall_s": None,
                    "worker": "",
                    "metrics": {},
                }
            store.append(make_row(spec, case, rev, result, attempts[case.key]))
            ran += 1
            bar.update(result["status"] == "ok")
    finally:
        try:
            client.close(timeout=10)
        finally:
            if cluster is not None:
                cluster.close(timeout=10)
    return ran
