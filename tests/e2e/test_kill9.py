"""kill -9 of a vehicle process, during a burst of PARAM_SETs and during a flight: the
--param-save file is whole (every parameter, one valid line each), no temp file is left
once the vehicle starts again, and the tlog holds whole records only (formats.tlog's
TlogWriter hands the OS whole records), is readable by pymavlink and `gcs_tools summary`,
and lost at most one simulated second."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import pytest
from pymavlink import mavutil
from test_udp_flights import MISSIONS, ROOT

from autopilot.sitl.processes import module_argv, run_captured, spawn_vehicle
from autopilot.sitl.pytest_plugin import free_udp_port
from autopilot.sitl.tlog_recorder import TLOG_EPOCH_US
from autopilot.sitl.vehicles import vehicle_class

pytestmark = pytest.mark.e2e


def start(port: int, *extra: str) -> subprocess.Popen:
    return spawn_vehicle(
        f"udpout:127.0.0.1:{port}", speedup=10, duration_s=600, extra=extra, cwd=ROOT, stdout=subprocess.DEVNULL
    )


def gcs_conn(port: int):
    c = mavutil.mavlink_connection(
        f"udpin:127.0.0.1:{port}", source_system=255, source_component=190, dialect="ardupilotmega"
    )
    assert c.wait_heartbeat(timeout=30) is not None
    return c


def check_param_file(path: str) -> None:
    n = len(vehicle_class("quadcopter")().params)
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    assert len(lines) == n, f"{len(lines)} lines, {n} parameters"
    for line in lines:
        name, value = line.split()
        float(value)


def tlog_records(path: str) -> tuple[int, int]:
    """(records, last stamp in sim us) read record by record; raises on a cut record."""
    data = open(path, "rb").read()
    i = n = 0
    last = 0
    while i < len(data):
        assert i + 11 <= len(data), f"cut record at byte {i} of {len(data)}"
        last = int.from_bytes(data[i : i + 8], "big") - TLOG_EPOCH_US
        magic = data[i + 8]
        assert magic in (0xFD, 0xFE), f"byte {i + 8} is 0x{magic:02x}, not a frame start"
        ln = data[i + 9]
        size = (12 + ln + (13 if data[i + 10] & 1 else 0)) if magic == 0xFD else 8 + ln
        assert i + 8 + size <= len(data), f"cut record at byte {i} of {len(data)}"
        i += 8 + size
        n += 1
    return n, last


@pytest.mark.parametrize("attempt", range(3))
def test_kill9_during_a_param_set_burst_leaves_the_param_file_whole(tmp_path, attempt):
    port = free_udp_port()
    psave = str(tmp_path / "vehicle.parm")
    v = start(port, "--param-save", psave)
    try:
        c = gcs_conn(port)
        i = 0
        deadline = time.monotonic() + 30
        # the burst goes on until the vehicle has saved at least once (a loaded machine may
        # not have read any of the first 300 yet), so the kill lands mid-burst, not before it
        while i < 300 + 37 * attempt or (not os.path.exists(psave) and time.monotonic() < deadline):
            c.mav.param_set_send(1, 1, b"WPNAV_SPEED", 500.0 + i % 50, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
            if i % 20 == 0:
                time.sleep(0.001)
            i += 1
        time.sleep(0.02 * attempt)
        os.kill(v.pid, signal.SIGKILL)
        v.wait(10)
        c.close()
    finally:
        if v.poll() is None:
            v.kill()
        v.communicate()
    check_param_file(psave)
    # a temp file a kill mid-save left is removed at the next start
    v = start(port, "--param-save", psave, "--duration", "0.5")
    assert v.wait(60) == 0
    leftovers = [n for n in os.listdir(tmp_path) if n != "vehicle.parm"]
    assert leftovers == [], leftovers
    check_param_file(psave)


def test_kill9_during_a_flight_leaves_a_readable_tlog_losing_at_most_a_second(tmp_path):
    port = free_udp_port()
    tlog = str(tmp_path / "flight.tlog")
    v = start(port, "--tlog", tlog, "--param-save", str(tmp_path / "p.parm"))
    fly = subprocess.Popen(
        module_argv(
            "gcs_tools",
            "fly-mission",
            os.path.join(MISSIONS, "quad_box_30m.waypoints"),
            "--connect",
            f"udpin:127.0.0.1:{port}",
            "--timeout",
            "120",
        ),
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and (not os.path.exists(tlog) or os.path.getsize(tlog) < 200_000):
            time.sleep(0.2)
        fly.kill()
        fly.communicate()
        watcher = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", dialect="ardupilotmega")
        last_ms = 0
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            m = watcher.recv_match(type="SYSTEM_TIME", blocking=True, timeout=0.2)
            if m is not None:
                last_ms = m.time_boot_ms
        os.kill(v.pid, signal.SIGKILL)
        v.wait(10)
        watcher.close()
    finally:
        for p in (v, fly):
            if p.poll() is None:
                p.kill()
        v.communicate()
    records, last_us = tlog_records(tlog)
    assert records > 1000 and last_ms > 0
    lost_s = last_ms / 1000 - last_us / 1e6
    print(
        f"tlog: {records} records, last at {last_us / 1e6:.2f} sim-s; vehicle was at >= {last_ms / 1000:.2f} s; "
        f"lost {lost_s:.2f} s"
    )
    assert lost_s <= 1.0
    # pymavlink reads every record, none as BAD_DATA: the writer hands the OS whole records
    # only. (The allowance of one record less was left from the buffered writer of f28a318,
    # whose last 8 KB chunk could end inside a record that pymavlink then dropped.)
    log = mavutil.mavlink_connection(tlog, dialect="ardupilotmega")
    n = bad = 0
    while (msg := log.recv_match()) is not None:
        n += 1
        bad += msg.get_type() == "BAD_DATA"
    assert (n, bad) == (records, 0)
    r = run_captured(module_argv("gcs_tools", "summary", tlog), cwd=ROOT, timeout=60)
    assert r.returncode == 0, r.stderr
    assert f"messages: {records} (" in r.stdout and "bad data skipped: 0 bytes" in r.stdout, r.stdout[:300]
