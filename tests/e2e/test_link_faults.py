"""The issue-13 table, end to end on loopback UDP: the vehicle process with seeded link faults
on its endpoint (`?loss=&dup=&reorder=&seed=`, simulated time) or behind the external
gcs_tools.linkproxy process (real sockets, wall time), and the real gcs_tools client."""

from __future__ import annotations

import os
import subprocess
import time

import pytest
from pymavlink import mavutil
from test_udp_flights import ROOT, gcs, stop

from autopilot.sitl.processes import module_argv, spawn_vehicle
from autopilot.sitl.pytest_plugin import free_udp_port as _port
from formats.wpl import load_wpl

pytestmark = pytest.mark.e2e


@pytest.fixture()
def free_udp_port() -> int:
    return _port()


BOX = os.path.join(ROOT, "missions", "quad_box_30m.waypoints")
SPEEDUP = 10


def vehicle(url: str, *extra: str, speedup: float = SPEEDUP, duration_s: float = 900):
    return spawn_vehicle(url, plant="quadcopter", speedup=speedup, duration_s=duration_s, extra=extra, cwd=ROOT)


def same_mission(got_path: str, want_path: str) -> None:
    """Identical to the file as MISSION_ITEM_INT carries it (positions in 1e-7 degrees)."""
    from dataclasses import replace

    got, want = load_wpl(got_path), load_wpl(want_path)
    assert len(got) == len(want)
    wire = [replace(w, lat_deg=round(w.lat_deg, 7), lon_deg=round(w.lon_deg, 7)) for w in want]
    assert [replace(g, lat_deg=round(g.lat_deg, 7), lon_deg=round(g.lon_deg, 7)) for g in got[1:]] == wire[1:]
    assert abs(got[0].lat - want[0].lat) < 2e-5 and abs(got[0].lon - want[0].lon) < 2e-5  # home


def upload_and_download(port: int, tmp_path) -> str:
    """Upload the box with gcs_tools, download it again (both must succeed); the downloaded file."""
    up = gcs(port, "mission", "upload", BOX, "--timeout", "90")
    assert up.returncode == 0, up.stderr
    out = str(tmp_path / "down.waypoints")
    down = gcs(port, "mission", "download", out, "--timeout", "90")
    assert down.returncode == 0, down.stderr
    return out


def tlog_messages(path: str, types: tuple[str, ...]) -> list:
    mlog = mavutil.mavlink_connection(path, dialect="ardupilotmega")
    out = []
    while True:
        m = mlog.recv_match(type=list(types))
        if m is None:
            return out
        out.append(m)


@pytest.mark.parametrize("faults", ["loss=0.5&seed=7", "dup=0.3&reorder=0.3&seed=8"])
def test_mission_upload_and_download_identical_through_the_faults(free_udp_port, tmp_path, faults):
    proc = vehicle(f"udpout:127.0.0.1:{free_udp_port}?{faults}")
    try:
        out = upload_and_download(free_udp_port, tmp_path)
    finally:
        stop(proc)
    same_mission(out, BOX)


def test_mission_round_trip_through_the_external_proxy(free_udp_port, tmp_path):
    listen = _port()
    proxy = subprocess.Popen(
        module_argv(
            "gcs_tools.linkproxy",
            "--listen",
            str(listen),
            "--gcs",
            str(free_udp_port),
            "--loss",
            "0.3",
            "--dup",
            "0.1",
            "--reorder",
            "0.1",
            "--delay-ms",
            "20",
            "--seed",
            "3",
            "--duration",
            "150",
        ),
        cwd=ROOT,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc = vehicle(f"udpout:127.0.0.1:{listen}")
    try:
        out = upload_and_download(free_udp_port, tmp_path)
    finally:
        stop(proc)
        proxy.terminate()
        _, err = proxy.communicate(timeout=10)
    same_mission(out, BOX)
    dropped = [int(line.split("dropped ")[1].split(",")[0]) for line in err.splitlines() if "dropped" in line]
    assert len(dropped) == 2 and all(d > 0 for d in dropped), err  # the proxy really lost packets


def test_params_dump_complete_at_50_percent_loss(free_udp_port, tmp_path):
    from autopilot.sitl.vehicles import vehicle_class

    names = set(vehicle_class("quadcopter")(seed=0).params.names())
    proc = vehicle(f"udpout:127.0.0.1:{free_udp_port}?loss=0.5&seed=11")
    try:
        out = str(tmp_path / "all.parm")
        r = gcs(free_udp_port, "params", "dump", out, "--timeout", "120")
        assert r.returncode == 0, r.stderr
    finally:
        stop(proc)
    got = {line.split()[0] for line in open(out) if line.strip()}
    assert got == names and len(names) > 100


def test_fly_mission_completes_at_30_percent_loss(free_udp_port, tmp_path):
    tlog = str(tmp_path / "v.tlog")
    proc = vehicle(f"udpout:127.0.0.1:{free_udp_port}?loss=0.3&seed=5", "--tlog", tlog)
    try:
        # --link-timeout 15: at 30 % loss a vehicle starved of CPU (a loaded machine) went 5 s
        # without a HEARTBEAT getting through before arming; losing the link is not this test
        r = gcs(free_udp_port, "fly-mission", BOX, "--timeout", "240", "--link-timeout", "15", timeout=300)
    finally:
        stop(proc)
    assert r.returncode == 0, r.stderr + r.stdout
    assert "mission complete: reached items" in r.stdout
    texts = [m.text for m in tlog_messages(tlog, ("STATUSTEXT",))]
    assert texts.count("Flight plan received: 6 items") >= 1
    assert "Reached command #5" in texts


def test_fly_mission_at_50_percent_loss_completes_or_leaves_the_vehicle_safe(free_udp_port, tmp_path):
    tlog = str(tmp_path / "v.tlog")
    proc = vehicle(f"udpout:127.0.0.1:{free_udp_port}?loss=0.5&seed=9", "--tlog", tlog)
    try:
        r = gcs(free_udp_port, "fly-mission", BOX, "--timeout", "150", timeout=240)
        time.sleep(1.0)  # let the vehicle act on a safe-mode command
    finally:
        stop(proc)
    msgs = tlog_messages(tlog, ("STATUSTEXT", "HEARTBEAT"))
    vehicle_hbs = [m for m in msgs if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1]
    texts = [m.text for m in msgs if m.get_type() == "STATUSTEXT"]
    armed = [bool(m.base_mode & 128) for m in vehicle_hbs]
    if any(armed):
        # never a half-uploaded mission flown: the whole plan was committed before arming
        first_armed = next(
            i
            for i, m in enumerate(msgs)
            if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1 and m.base_mode & 128
        )
        committed = [m.text for m in msgs[:first_armed] if m.get_type() == "STATUSTEXT"]
        assert "Flight plan received: 6 items" in committed
    assert r.returncode in (0, 1, 3, 4, 5), r.stderr  # the documented exit codes
    if r.returncode == 0:
        assert "mission complete" in r.stdout
    else:
        last = vehicle_hbs[-1]
        safe = (not last.base_mode & 128) or last.custom_mode in (6, 9)  # disarmed, RTL or LAND
        assert safe, (r.returncode, r.stderr, texts[-5:])
        assert "vehicle made safe" in r.stdout or not any(armed), r.stdout[-500:]


def test_clear_right_after_an_abandoned_upload_is_accepted(free_udp_port):
    proc = vehicle(f"udpout:127.0.0.1:{free_udp_port}")
    try:
        c = mavutil.mavlink_connection(
            f"udpin:127.0.0.1:{free_udp_port}", source_system=255, source_component=190, dialect="ardupilotmega"
        )
        assert c.wait_heartbeat(timeout=30)
        c.mav.mission_count_send(1, 1, 5, 0)  # start an upload, then walk away
        assert c.recv_match(type="MISSION_REQUEST", blocking=True, timeout=10) is not None
        c.close()
        t0 = time.monotonic()
        r = gcs(free_udp_port, "mission", "clear", "--timeout", "20")
        assert r.returncode == 0, r.stderr
        assert time.monotonic() - t0 < 10
    finally:
        stop(proc)


def _failsafe_run(port: int, port77: int, speedup: float, tmp_path) -> tuple[float, float, float]:
    """Fly up with our GCS, keep a second GCS (sysid 77) heartbeating, stop ours; returns
    (last sysid-255 HEARTBEAT received, GCS Failsafe text, first RTL HEARTBEAT), sim s."""
    from gcs_tools.connect import open_link
    from gcs_tools.guided import arm_when_ready, takeoff, wait_altitude

    parm = tmp_path / f"fs{speedup:g}.parm"
    parm.write_text("FS_GCS_ENABLE 1\nFS_GCS_TIMEOUT 5\n")
    tlog = str(tmp_path / f"fs{speedup:g}.tlog")
    proc = vehicle(
        f"udpout:127.0.0.1:{port}",
        "--mavlink",
        f"udpin:127.0.0.1:{port77}",
        "--params",
        str(parm),
        "--tlog",
        tlog,
        speedup=speedup,
        duration_s=120,
    )
    other = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port77}", source_system=77, dialect="ardupilotmega")
    try:
        link = open_link(f"udpin:127.0.0.1:{port}", wait_timeout=30)
        link.set_deadline(120)
        link.request_streams()
        arm_when_ready(link)
        takeoff(link, 10.0)
        wait_altitude(link, 8.0)
        t_stop = link.vehicle_time_s()
        link.close()  # our GCS falls silent
        end = time.monotonic() + 12.0 / speedup + 3.0
        while time.monotonic() < end:  # 77 goes on at 1 Hz of wall time
            other.mav.heartbeat_send(6, 8, 0, 0, 4)
            time.sleep(0.2)
    finally:
        other.close()
        stop(proc)
    msgs = tlog_messages(tlog, ("HEARTBEAT", "STATUSTEXT"))
    ours = [m._timestamp for m in msgs if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 255]
    fs = [m._timestamp for m in msgs if m.get_type() == "STATUSTEXT" and m.text == "GCS Failsafe: RTL"]
    rtl = [m._timestamp for m in msgs if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1 and m.custom_mode == 6]
    assert fs and rtl, "no failsafe in the tlog"
    assert t_stop is not None
    return ours[-1], fs[0], rtl[0]


def test_gcs_failsafe_in_simulated_time_at_two_speedups_despite_a_second_gcs(free_udp_port, tmp_path):
    delays = []
    for speedup in (5.0, 20.0):
        last, fs, rtl = _failsafe_run(free_udp_port, _port(), speedup, tmp_path)
        assert 0 <= rtl - fs <= 1.0  # the next 1 Hz HEARTBEAT shows RTL
        delays.append(fs - last)
    # FS_GCS_TIMEOUT 5 simulated s after the last heartbeat of sysid 255, to one poll (20 ms)
    assert all(5.0 < d <= 5.05 for d in delays), delays
