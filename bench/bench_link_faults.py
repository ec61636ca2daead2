"""How long gcs_tools takes through seeded link faults (issue 13, point 2), end to end on
loopback UDP: a quadcopter process with `?loss=...` on its endpoint at --speedup and the real
gcs_tools CLI. Prints, per case, the exit code, the wall seconds and what came back.

    .venv/bin/python bench/bench_link_faults.py --speedup 10 --seeds 3
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from autopilot.sitl.processes import free_port, module_argv, run_captured, spawn_vehicle  # noqa: E402

BOX = os.path.join(ROOT, "missions", "quad_box_30m.waypoints")
CASES = [
    ("upload+download, 50 % loss", "loss=0.5", "mission"),
    ("upload+download, 30 % dup + 30 % reorder", "dup=0.3&reorder=0.3", "mission"),
    ("params dump, 50 % loss", "loss=0.5", "params"),
    ("fly-mission box, 30 % loss", "loss=0.3", "fly"),
    ("fly-mission box, 50 % loss", "loss=0.5", "fly"),
]


def gcs(p: int, *args: str, timeout: float = 300) -> tuple[int, float, str]:
    t0 = time.monotonic()
    r = run_captured(module_argv("gcs_tools", *args, "--connect", f"udpin:127.0.0.1:{p}"), cwd=ROOT, timeout=timeout)
    return r.returncode, time.monotonic() - t0, (r.stdout + r.stderr).strip().splitlines()[-1:]


def run_case(faults: str, kind: str, seed: int, speedup: float, tmp: str) -> list[tuple[int, float, str]]:
    p = free_port()
    veh = spawn_vehicle(
        f"udpout:127.0.0.1:{p}?{faults}&seed={seed}",
        speedup=speedup,
        duration_s=3000,
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        if kind == "mission":
            out = os.path.join(tmp, f"down{seed}.waypoints")
            return [
                gcs(p, "mission", "upload", BOX, "--timeout", "120"),
                gcs(p, "mission", "download", out, "--timeout", "120"),
            ]
        if kind == "params":
            return [gcs(p, "params", "dump", os.path.join(tmp, f"p{seed}.parm"), "--timeout", "120")]
        return [gcs(p, "fly-mission", BOX, "--timeout", "240")]
    finally:
        veh.terminate()
        veh.wait(timeout=10)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speedup", type=float, default=10.0)
    ap.add_argument("--seeds", type=int, default=3, help="runs per case (seeds 1..N)")
    ap.add_argument("--case", default="", help="run only the cases whose label contains this")
    a = ap.parse_args()
    if not 1 <= a.seeds <= 10:
        ap.error("--seeds must be 1..10")
    print(f"speedup {a.speedup:g}, seeds 1..{a.seeds}, load {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        for label, faults, kind in CASES:
            if a.case not in label:
                continue
            runs = [run_case(faults, kind, seed, a.speedup, tmp) for seed in range(1, a.seeds + 1)]
            for step in range(len(runs[0])):
                codes = [r[step][0] for r in runs]
                walls = [r[step][1] for r in runs]
                name = label if len(runs[0]) == 1 else f"{label} [{('upload', 'download')[step]}]"
                print(
                    f"{name:55s} exit codes {codes}, wall s median {statistics.median(walls):.1f} "
                    f"max {max(walls):.1f}; last line: {runs[-1][step][2]}",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
