#!/usr/bin/env python3
"""Speed of every registered vehicle: the whole stack (plant, sensors, estimator, control,
default telemetry to a loopback UDP sink) run as fast as possible, flying: armed in its GUIDED
role (a Blimp's LOITER) with a takeoff to 10 m (the 747 is airborne already and circles).
Each vehicle first does what `python -m autopilot run` does around its first tick
(`prepare()`, then `warm_up()` and `use_compiled_physics()`, which the CLI runs in a thread at
--speedup 0: deferred designs and the numba-compiled physics steps of the quadcopter, airship,
DORA and 747;
MAVSITL_JIT=0 times the pure-Python step).

Prints per plant the real-time factor (median of --repeat runs) and, from one more run with
every scheduler task timed, the microseconds of wall time spent per simulated second in each
task (physics, each sensor, control, mavlink, ...). Where the stack flies on the shared
estimator (`stack.estimator`), its time is taken out of the sensor tasks that feed it and
shown as `estimator`; `sched` is the scheduler's own overhead (wall time not inside a task).
With --peer PYTHON it times ../shared/bench/rotorpy_peer.py in the same run and prints the
ratio of each plant's real-time factor to RotorPy's.

Usage: python bench/bench_vehicles.py [--plant NAME|all] [--seconds 30] [--repeat 3] [--peer PY]
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads, as python -m autopilot does
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from autopilot.mavlink.endpoints import open_transport  # noqa: E402
from autopilot.sitl.pacer import Pacer  # noqa: E402
from autopilot.sitl.runner import attach_mavlink  # noqa: E402
from autopilot.sitl.vehicles import PLANTS, vehicle_class  # noqa: E402

ESTIMATOR_INPUTS = ("imu", "gps", "baro", "mag")


class TaskTimer:
    """Wraps every scheduler task (and the shared estimator's inputs) with a wall-clock
    accumulator. The wrappers cost a little, so rates come from untimed runs."""

    def __init__(self, vehicle) -> None:
        self.spent: dict[str, float] = {}
        clock = time.perf_counter
        for task in vehicle.sched.tasks:
            task.fn = self._wrap(task.name, task.fn, clock)
        vehicle.sched._table = None
        est = getattr(vehicle.stack, "estimator", None)
        self.in_estimator: dict[str, float] = {}
        if est is not None:
            for name in ESTIMATOR_INPUTS:
                setattr(est, name, self._wrap_est(name, getattr(est, name), clock))

    def _wrap(self, name, fn, clock):
        spent = self.spent
        spent.setdefault(name, 0.0)

        def timed(now_us):
            t0 = clock()
            fn(now_us)
            spent[name] += clock() - t0

        return timed

    def _wrap_est(self, name, fn, clock):
        spent = self.in_estimator
        spent[name] = 0.0

        def timed(sample):
            t0 = clock()
            fn(sample)
            spent[name] += clock() - t0

        return timed

    def reset(self) -> None:
        for k in self.spent:
            self.spent[k] = 0.0
        for k in self.in_estimator:
            self.in_estimator[k] = 0.0


def one_run(plant: str, seconds: float, timed: bool = False) -> tuple[float, str, dict[str, float]]:
    """Real-time factor, flight state and (if timed) microseconds per simulated second per task."""
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    sink.setblocking(False)
    v = vehicle_class(plant)(seed=7)
    v.prepare()
    v.warm_up()  # what the CLI does in a thread after the first HEARTBEAT (designs, and at
    v.use_compiled_physics()  # --speedup 0 the compiled physics step)
    server = attach_mavlink(v, [open_transport(f"udpout:127.0.0.1:{sink.getsockname()[1]}")], Pacer(0))
    timer = TaskTimer(v) if timed else None
    s = v.stack
    v.run_until(lambda: s.est.position_ok, 60)
    state = "disarmed"
    if s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0:
        s.takeoff(10.0)
        v.run_for(5.0)
        state = f"{'on the ground' if s.landed else 'flying'} in {s.mode.name}"
    if timer:
        timer.reset()
    t0, c0 = time.perf_counter(), time.process_time()
    end = v.sched.time_us + int(seconds * 1e6)
    while v.sched.time_us < end:
        v.run_for(1.0)
        while True:
            try:
                sink.recv(65535)
            except BlockingIOError:
                break
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    server.close()
    sink.close()
    breakdown: dict[str, float] = {}
    if timer:
        per = 1e6 / seconds
        for name, sec in timer.spent.items():
            breakdown[name] = sec * per
        # the estimator's time is inside the sensor task of the same name (else in control)
        for name, sec in timer.in_estimator.items():
            owner = name if name in breakdown else "control"
            breakdown[owner] -= sec * per
        if timer.in_estimator:
            breakdown["estimator"] = sum(timer.in_estimator.values()) * per
        breakdown["sched"] = (wall - sum(timer.spent.values())) * per
        breakdown["total"] = wall * per
    one_run.last_cpu_rtf = seconds / cpu if cpu > 0 else float("inf")
    return seconds / wall, state, breakdown


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--plant", default="all", choices=("all", *PLANTS))
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-breakdown", action="store_true", help="skip the timed run")
    ap.add_argument("--peer", metavar="PYTHON", help="interpreter with rotorpy installed")
    a = ap.parse_args()
    plants = list(PLANTS) if a.plant == "all" else [a.plant]
    results = {}
    for plant in plants:
        rtfs, cpus, state = [], [], ""
        for _ in range(a.repeat):
            rtf, state, _ = one_run(plant, a.seconds)
            rtfs.append(rtf)
            cpus.append(one_run.last_cpu_rtf)
        results[plant] = statistics.median(rtfs)
        # rtf_cpu: simulated seconds per CPU second of this process (less sensitive than the
        # wall-clock figure to other processes on a shared machine)
        print(
            f"{plant:12s} {state:22s} sim_s={a.seconds:g} rtf_median={results[plant]:.1f} "
            f"rtf_min={min(rtfs):.1f} rtf_max={max(rtfs):.1f} rtf_cpu_median={statistics.median(cpus):.1f}",
            flush=True,
        )
        if not a.no_breakdown:
            _, _, bd = one_run(plant, a.seconds, timed=True)
            print(f"{'':12s} us per sim s: " + " ".join(f"{k}={v:.0f}" for k, v in bd.items()), flush=True)
    if a.peer:
        from bench_sitl import peer

        p = peer(a.peer, 10.0)
        if p:
            for plant, rtf in results.items():
                print(f"ratio {plant}/rotorpy = {rtf / p:.1f}")


if __name__ == "__main__":
    main()
