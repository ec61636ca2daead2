#!/usr/bin/env python3
"""Full-stack speed: plant (1200 Hz RK4), sensors, estimator, controllers (400 Hz) and the
default MAVLink telemetry to a loopback UDP sink, as fast as possible through 60 simulated
seconds of AUTO flight (the box mission). Prints the real-time factor; with --peer PYTHON it
also times ../shared/bench/rotorpy_peer.py under that interpreter and prints the ratio.

Usage: python bench/bench_sitl.py [--seconds 60] [--repeat 3] [--peer /path/to/python]
"""

from __future__ import annotations

import argparse
import os
import re
import socket
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads, as python -m autopilot does
sys.path.insert(0, os.path.dirname(HERE))

from autopilot import mission as mi  # noqa: E402
from autopilot.mavlink.endpoints import open_transport  # noqa: E402
from autopilot.sitl.copter import SimVehicle  # noqa: E402
from autopilot.sitl.pacer import Pacer  # noqa: E402
from autopilot.sitl.runner import attach_mavlink  # noqa: E402
from autopilot.vehicles.copter import modes as md  # noqa: E402
from gcs_tools.waypoints import load_wpl  # noqa: E402

MISSION = os.path.join(os.path.dirname(HERE), "missions", "quad_box_30m.waypoints")


def mission_items() -> list[mi.MissionItem]:
    return load_wpl(MISSION)


def one_run(seconds: float, can_mirror: bool = False) -> tuple[float, int]:
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    port = sink.getsockname()[1]
    v = SimVehicle(seed=7)
    listener = None
    if can_mirror:
        import can

        from autopilot.can_mirror.buses import open_bus

        channel = f"bench-{time.monotonic_ns()}"
        v.attach_can(open_bus(f"virtual:{channel}"))
        listener = can.Bus(interface="virtual", channel=channel)
    server = attach_mavlink(v, [open_transport(f"udpout:127.0.0.1:{port}")], Pacer(0))
    c = v.copter
    c.set_mission(mission_items())
    v.run_until(lambda: c.est.position_ok, 30)
    c.set_mode(md.GUIDED)
    c.arm()
    c.mission_start()
    sink.setblocking(False)
    received = 0
    t0 = time.perf_counter()
    end = v.sched.time_us + int(seconds * 1e6)
    while v.sched.time_us < end:
        v.run_for(1.0)
        while True:  # drain the sink like a GCS would
            try:
                received += len(sink.recv(65535))
            except BlockingIOError:
                break
        while listener is not None and listener.recv(timeout=0) is not None:
            pass
    wall = time.perf_counter() - t0
    server.close()
    sink.close()
    if listener is not None:
        listener.shutdown()
        v.can_mirror.close()
    return seconds / wall, received


def peer(python: str, seconds: float) -> float | None:
    script = os.path.join(os.path.dirname(os.path.dirname(HERE)), "shared", "bench", "rotorpy_peer.py")
    out = subprocess.run(
        [python, script, "--rate", "400", "--seconds", str(seconds), "--repeat", "3"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    print(out.stdout.strip() or out.stderr.strip()[-500:])
    m = re.search(r"rtf_median=([0-9.]+)", out.stdout)
    return float(m.group(1)) if m else None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--peer", metavar="PYTHON", help="interpreter with rotorpy installed")
    ap.add_argument("--can", action="store_true", help="also mirror the motors as DroneCAN (400 Hz, virtual bus)")
    a = ap.parse_args()
    rtfs = []
    for _ in range(a.repeat):
        rtf, nbytes = one_run(a.seconds, a.can)
        rtfs.append(rtf)
    print(
        f"mavsitl quadcopter physics_hz=1200 control_hz=400 sim_s={a.seconds:g} AUTO box mission, "
        f"{'DroneCAN mirror 400 Hz, ' if a.can else ''}"
        f"telemetry {nbytes / a.seconds / 1000:.1f} kB/s to loopback: rtf_median={statistics.median(rtfs):.1f} "
        f"rtf_min={min(rtfs):.1f} rtf_max={max(rtfs):.1f}"
    )
    if a.peer:
        p = peer(a.peer, 10.0)
        if p:
            print(
                f"ratio mavsitl/rotorpy (full stack at 1200 Hz vs rotorpy plant+SE3 at 400 Hz) = "
                f"{statistics.median(rtfs) / p:.1f}"
            )


if __name__ == "__main__":
    main()
