#!/usr/bin/env python3
"""Speed of every registered vehicle: the whole stack (plant, sensors, estimator, control,
default telemetry to a loopback UDP sink) run as fast as possible, flying: armed in its GUIDED
role (a Blimp's LOITER) with a takeoff to 10 m (the 747 is airborne already and circles). Prints the real-time factor per plant and, with
--peer PYTHON, the ratio to ../shared/bench/rotorpy_peer.py timed in the same run.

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
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from autopilot.mavlink.endpoints import open_transport  # noqa: E402
from autopilot.sitl.pacer import Pacer  # noqa: E402
from autopilot.sitl.runner import attach_mavlink  # noqa: E402
from autopilot.sitl.vehicles import PLANTS, vehicle_class  # noqa: E402


def one_run(plant: str, seconds: float) -> tuple[float, str]:
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    sink.setblocking(False)
    v = vehicle_class(plant)(seed=7)
    server = attach_mavlink(v, [open_transport(f"udpout:127.0.0.1:{sink.getsockname()[1]}")], Pacer(0))
    s = v.stack
    v.run_until(lambda: s.est.position_ok, 60)
    state = "disarmed"
    if s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0:
        s.takeoff(10.0)
        v.run_for(5.0)
        state = f"{'on the ground' if s.landed else 'flying'} in {s.mode.name}"
    t0 = time.perf_counter()
    end = v.sched.time_us + int(seconds * 1e6)
    while v.sched.time_us < end:
        v.run_for(1.0)
        while True:
            try:
                sink.recv(65535)
            except BlockingIOError:
                break
    wall = time.perf_counter() - t0
    server.close()
    sink.close()
    return seconds / wall, state


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--plant", default="all", choices=("all", *PLANTS))
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--peer", metavar="PYTHON", help="interpreter with rotorpy installed")
    a = ap.parse_args()
    plants = list(PLANTS) if a.plant == "all" else [a.plant]
    results = {}
    for plant in plants:
        rtfs, state = [], ""
        for _ in range(a.repeat):
            rtf, state = one_run(plant, a.seconds)
            rtfs.append(rtf)
        results[plant] = statistics.median(rtfs)
        print(f"{plant:12s} {state:22s} sim_s={a.seconds:g} rtf_median={results[plant]:.1f} "
              f"rtf_min={min(rtfs):.1f} rtf_max={max(rtfs):.1f}", flush=True)
    if a.peer:
        from bench_sitl import peer
        p = peer(a.peer, 10.0)
        if p:
            for plant, rtf in results.items():
                print(f"ratio {plant}/rotorpy = {rtf / p:.1f}")


if __name__ == "__main__":
    main()
