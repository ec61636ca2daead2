"""The case runner: `run_case(case) -> row`, a pure function of the case.

It builds the vehicle from the registry, flies the scenario in simulated time and returns the
metrics, the wall time and, if the flight raised, `status = "failed"` with the error. It does not
import Dask, so a case can be run (and tested) alone:

    from autopilot.campaign.runner import run_case
    run_case({"plant": "quadcopter", "controller": "lqr", "scenario": "step-xyz", "seed": 1,
              "params": {"SIM_WIND_SPD": 3.0}})
"""

from __future__ import annotations

import math
import os
import time
import traceback

from autopilot.campaign import scenarios as sc
from autopilot.campaign.store import FIRST_COLUMNS, STATUS_COLUMNS

# a column name a metric may not take (they are the row's own)
RESERVED = (*FIRST_COLUMNS, *STATUS_COLUMNS)


def run_case(case: dict) -> dict:
    """Fly one case; never raises for a failing flight. Returns {status, error, wall_s, worker,
    metrics}. The metrics depend only on the case (same numbers on any worker, in any order)."""
    start = time.perf_counter()
    try:
        metrics = sc.run_scenario(
            case["plant"],
            case["controller"],
            case["scenario"],
            int(case["seed"]),
            dict(case.get("params", {})),
            dict(case.get("limits", {})),
        )
        status, error = "ok", ""
        clean = {}
        for k, v in metrics.items():
            if k in RESERVED:
                raise ValueError(f"metric name {k!r} is reserved")
            clean[k] = float(v) if v is not None else math.nan
        metrics = clean
    except Exception as exc:  # a raising run is a failed row, not a lost campaign
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else ""
        status, error = "failed", f"{type(exc).__name__}: {exc}{where}"
        # a flight ended early (mission_end.FlightEnded) keeps the metrics of the part flown
        metrics = {k: float(v) for k, v in getattr(exc, "metrics", {}).items() if k not in RESERVED}
    return {
        "status": status,
        "error": error,
        "wall_s": time.perf_counter() - start,
        "worker": f"{os.uname().nodename}:{os.getpid()}",
        "metrics": metrics,
    }
