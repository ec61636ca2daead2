#!/usr/bin/env python3
"""Start-up time: wall seconds from launching `python -m autopilot run` to the first HEARTBEAT
it sends (a UDP socket on 127.0.0.1 listens where the vehicle's udpout points). Median of
--repeat launches per plant; also prints the interpreter's own bare start-up for scale.

Each plant first runs once with an empty design memo (a fresh MAVSITL_CACHE_DIR, see
autopilot/control/design_cache.py: DORA's pole placement) and that launch is printed as
"first"; the measured launches then find the memo filled, as every launch after a user's first.

Usage: python bench/bench_startup.py [--plant NAME|all] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
from autopilot.sitl.processes import spawn, vehicle_argv  # noqa: E402

# as on a user's machine: compiled modules are cached (__pycache__), so only the first launch
# after a change compiles; one unmeasured launch per plant does that
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}

PLANT_NAMES = ("quadcopter", "airship", "dora", "b747", "b747-consistent")


def first_heartbeat_s(plant: str, env: dict, timeout_s: float = 120.0) -> float:
    """Seconds from Popen to the first datagram that holds a MAVLink 2 HEARTBEAT (msgid 0)."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.05)
    port = sock.getsockname()[1]
    t0 = time.perf_counter()
    proc = spawn(
        vehicle_argv(f"udpout:127.0.0.1:{port}", plant=plant, duration_s=60),
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
    )
    try:
        while time.perf_counter() - t0 < timeout_s:
            try:
                data = sock.recv(65535)
            except TimeoutError:
                if proc.poll() is not None:
                    raise RuntimeError(f"{plant}: vehicle exited with {proc.returncode} before a HEARTBEAT") from None
                continue
            # MAVLink 2 frame: 0xFD, len, incompat, compat, seq, sysid, compid, msgid (3 bytes LE)
            if len(data) >= 10 and data[0] == 0xFD and data[7:10] == b"\x00\x00\x00":
                return time.perf_counter() - t0
        raise RuntimeError(f"{plant}: no HEARTBEAT within {timeout_s} s")
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        sock.close()


def bare_python_s() -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True, env=ENV)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--plant", default="quadcopter", choices=("all", *PLANT_NAMES))
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    bare = statistics.median(bare_python_s() for _ in range(a.repeat))
    print(f"bare interpreter start-up: {bare:.3f} s")
    for plant in PLANT_NAMES if a.plant == "all" else (a.plant,):
        with tempfile.TemporaryDirectory() as memo:
            env = {**ENV, "MAVSITL_CACHE_DIR": memo}
            first = first_heartbeat_s(plant, env)  # also writes the bytecode caches
            ts = [first_heartbeat_s(plant, env) for _ in range(a.repeat)]
        print(
            f"{plant:16s} first HEARTBEAT after {statistics.median(ts):.3f} s "
            f"(median of {a.repeat}, min {min(ts):.3f}, max {max(ts):.3f}; first launch {first:.3f})",
            flush=True,
        )


if __name__ == "__main__":
    main()
