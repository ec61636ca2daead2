"""The vehicle's DroneCAN mirror seen from another process: over MAVLink (MAVCAN, loopback
UDP, the route a GCS link gives) and over SLCAN on a pseudo-terminal (no vcan needed)."""

from __future__ import annotations

import os
import re
import subprocess

import pytest
from test_udp_flights import ROOT, free_udp_port, stop

from autopilot.sitl.processes import module_argv, run_captured, spawn_vehicle

pytestmark = pytest.mark.e2e


def vehicle(port: int, can_spec: str) -> subprocess.Popen:
    return spawn_vehicle(f"udpout:127.0.0.1:{port}", speedup=2, duration_s=120, extra=("--can", can_spec), cwd=ROOT)


def monitor(bus: str, count: int = 2, timeout: float = 40.0) -> subprocess.CompletedProcess:
    return run_captured(
        module_argv("gcs_tools", "can-monitor", "--bus", bus, "--count", str(count)), cwd=ROOT, timeout=timeout
    )


def test_mavcan_forwards_the_bus_over_the_gcs_udp_link():
    port = free_udp_port()
    veh = vehicle(port, "virtual:e2e-mavcan")
    try:
        assert "CAN: DroneCAN node 10" in veh.stderr.readline()  # up before the monitor starts
        res = monitor(f"mavcan:udpin:127.0.0.1:{port}", count=3)
    finally:
        stop(veh)
    assert res.returncode == 0, res.stdout + res.stderr
    assert re.search(r"RawCommand n10 .*esc \d+ \d+ \d+ \d+", res.stdout), res.stdout
    assert "NodeStatus n10" in res.stdout


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="no pseudo-terminals on this platform")
def test_slcan_pty_route_reaches_another_process(tmp_path):
    link = str(tmp_path / "slcan0")
    port = free_udp_port()
    veh = vehicle(port, f"slcan-pty:{link}")
    try:
        assert "CAN: DroneCAN node 10" in veh.stderr.readline()
        res = monitor(f"slcan:{link}")
    finally:
        stop(veh)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "RawCommand n10" in res.stdout and "NodeStatus n10" in res.stdout


def test_unknown_can_interface_fails_at_start():
    res = run_captured(
        module_argv("autopilot", "run", "--can", "carrier-pigeon:1", "--duration", "1"), cwd=ROOT, timeout=30
    )
    assert res.returncode == 2
    assert "carrier-pigeon:1" in res.stderr
