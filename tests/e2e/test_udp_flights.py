"""End to end on loopback UDP: the vehicle process and the real gcs_tools client (pymavlink)
in separate processes, at speedup 10. The flown path (GLOBAL_POSITION_INT as the GCS records
it) is checked against the mission's waypoints."""

from __future__ import annotations

import csv
import math
import os
import signal
import subprocess
import time

import pytest

from autopilot.frames import geodetic_to_ne
from autopilot.sitl.processes import module_argv, run_captured, spawn_vehicle
from autopilot.sitl.pytest_plugin import free_udp_port  # noqa: F401  (shared with the other e2e tests)
from gcs_tools.waypoints import load_wpl

pytestmark = pytest.mark.e2e

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MISSIONS = os.path.join(ROOT, "missions")
SPEEDUP = 10
# Measured on the GCS-reported position (GLOBAL_POSITION_INT), more than 3 m from either end
# of a leg when every waypoint stopped: worst 0.35 / 0.12 / 0.11 m (box seed 1 / survey seed 2 /
# loiter seed 3) under the PID cascade, 0.38 / 0.35 / 0.13 m under LQR; since waypoints are
# flown through, more than CORNER_M from every corner: 0.39 / 0.26 / 0.12 m (PID), 0.53 / 0.36 /
# 0.42 m (LQR).
CROSS_TRACK_BOUND_M = 0.75
PASS_RADIUS_M = 2.5
CORNER_M = 6.0  # the corner zone left out of the cross-track check


def start_vehicle(
    port: int, *extra: str, plant: str = "quadcopter", speedup: float = SPEEDUP, duration_s: float = 900
) -> subprocess.Popen:
    """A vehicle process sending to the GCS port (also used by the other vehicles' e2e tests)."""
    return spawn_vehicle(
        f"udpout:127.0.0.1:{port}", plant=plant, speedup=speedup, duration_s=duration_s, extra=extra, cwd=ROOT
    )


def stop(proc: subprocess.Popen) -> tuple[int, str]:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    try:
        _out, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        _out, err = proc.communicate()
    return proc.returncode, err


def gcs(port: int, *args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return run_captured(
        module_argv("gcs_tools", *args, "--connect", f"udpin:127.0.0.1:{port}"), cwd=ROOT, timeout=timeout
    )


def read_track(path: str) -> list[dict]:
    with open(path, newline="") as fh:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def fly_mission_and_stop(
    veh: subprocess.Popen, port: int, mission: str, track_csv: str, timeout_s: int = 90, wall_s: float = 100
) -> tuple[subprocess.CompletedProcess, int, str]:
    """`gcs_tools fly-mission --timeout TIMEOUT_S` against a started vehicle (killed after
    WALL_S), then stop it; checks that the mission flew (exit 0) and returns (gcs result,
    vehicle exit code, vehicle stderr). The wall-clock budget is loose (a loaded machine
    cannot hold 60x: the 747 then fell behind its pace 35 582 times and ran out of 35 s); a
    flight that keeps its pace ends when it lands, whatever the budget."""
    try:
        res = gcs(port, "fly-mission", mission, "--track-csv", track_csv, "--timeout", str(timeout_s), timeout=wall_s)
    finally:
        rc, err = stop(veh)
    assert res.returncode == 0, f"fly-mission failed:\n{res.stdout}\n{res.stderr}\nvehicle:\n{err[-2000:]}"
    return res, rc, err


def altitude_ramp_and_stop(
    veh: subprocess.Popen, port: int, track_csv: str, *args: str, timeout_s: int, wall_s: float
) -> list[dict]:
    """`gcs_tools altitude-ramp ARGS --timeout TIMEOUT_S` against a started vehicle (killed
    after WALL_S), then stop it; checks exit 0 and returns the GCS-recorded track."""
    try:
        res = gcs(port, "altitude-ramp", *args, "--track-csv", track_csv, "--timeout", str(timeout_s), timeout=wall_s)
    finally:
        stop(veh)
    assert res.returncode == 0, res.stdout + res.stderr
    return read_track(track_csv)


def climb_rate(rows: list[dict], low_m: float, high_m: float) -> tuple[int, float]:
    """(samples, m/s) of the climb between two relative altitudes of a recorded track."""
    mid = [(r["time_boot_ms"] / 1000.0, r["relative_alt_m"]) for r in rows if low_m < r["relative_alt_m"] < high_m]
    return len(mid), (mid[-1][1] - mid[0][1]) / (mid[-1][0] - mid[0][0])


def seg_distance(p, a, b) -> float:
    ax, ay = b[0] - a[0], b[1] - a[1]
    L2 = ax * ax + ay * ay
    if L2 < 1e-9:
        return math.hypot(p[0] - a[0], p[1] - a[1])
    t = max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / L2))
    return math.hypot(p[0] - a[0] - t * ax, p[1] - a[1] - t * ay)


def legs(items):
    """(seq, start NE, end NE) for each horizontal leg between positioned nav items."""
    home = (items[0].lat, items[0].lon)
    pts, out = [(0.0, 0.0)], []
    for it in items[1:]:
        if it.command in (16, 19, 21) and (it.lat or it.lon):
            ne = geodetic_to_ne(home[0], home[1], it.lat, it.lon)
            out.append((it.seq, pts[-1], ne))
            pts.append(ne)
        elif it.command == 20:
            out.append((it.seq, pts[-1], (0.0, 0.0)))
            pts.append((0.0, 0.0))
    return out


@pytest.mark.parametrize("controller", ["pid", "lqr"])
@pytest.mark.parametrize(
    "mission,seed",
    [("quad_box_30m.waypoints", 1), ("quad_survey_lawnmower.waypoints", 2), ("quad_loiter_speed.waypoints", 3)],
)
def test_fly_mission_over_udp_follows_the_waypoints(tmp_path, mission, seed, controller):
    port = free_udp_port()
    veh = start_vehicle(port, "--seed", str(seed), "--controller", controller)
    track_csv = str(tmp_path / "track.csv")
    res, rc, err = fly_mission_and_stop(
        veh, port, os.path.join(MISSIONS, mission), track_csv, timeout_s=100, wall_s=130
    )
    assert rc == 0, err
    items = load_wpl(os.path.join(MISSIONS, mission))
    home = (items[0].lat, items[0].lon)
    track = read_track(track_csv)
    assert len(track) > 100
    pts = [(geodetic_to_ne(home[0], home[1], r["lat_deg"], r["lon_deg"]), int(r["mission_seq"]), r) for r in track]
    # every positioned waypoint was passed within PASS_RADIUS_M
    for seq, _a, b in legs(items):
        closest = min(math.hypot(p[0] - b[0], p[1] - b[1]) for p, _s, _r in pts)
        assert closest < PASS_RADIUS_M, f"{mission}: item {seq} passed at {closest:.2f} m"
    # mid-leg cross-track error: distance to the nearest leg, away from the corners (the
    # acceptance radius cuts them and a hold-0 waypoint is flown through, its corner rounded
    # from about the braking distance, 5 m at 5 m/s, before it: the reported mission_seq
    # changes there, so points are not matched to a leg by it)
    worst = 0.0
    flown = [(a, b) for _seq, a, b in legs(items) if math.hypot(b[0] - a[0], b[1] - a[1]) >= 8.0]
    corners = [b for _seq, _a, b in legs(items)] + [(0.0, 0.0)]
    for p, _s, _r in pts:
        if min(math.hypot(p[0] - c[0], p[1] - c[1]) for c in corners) > CORNER_M:
            worst = max(worst, min(seg_distance(p, a, b) for a, b in flown))
    print(f"{mission} {controller}: worst mid-leg cross-track {worst:.2f} m")
    assert worst < CROSS_TRACK_BOUND_M, f"{mission}: cross-track {worst:.2f} m"
    assert "Reached" in res.stdout or "reached" in res.stdout
    final = track[-1]
    assert final["relative_alt_m"] < 0.5  # it landed


def test_params_set_get_and_refusal_over_udp(tmp_path):
    port = free_udp_port()
    save = str(tmp_path / "eeprom.parm")
    veh = start_vehicle(port, "--param-save", save)
    try:
        ok = gcs(port, "params", "set", "WPNAV_SPEED", "750", timeout=30)
        bad = gcs(port, "params", "set", "WPNAV_SPEED", "99999", timeout=30)
        got = gcs(port, "params", "get", "WPNAV_SPEED", timeout=30)
        dump = gcs(port, "params", "dump", str(tmp_path / "dump.parm"), timeout=60)
    finally:
        rc, err = stop(veh)
    assert ok.returncode == 0, ok.stderr
    assert bad.returncode == 1 and "750" in (bad.stdout + bad.stderr)
    assert "750" in got.stdout
    assert dump.returncode == 0
    lines = open(tmp_path / "dump.parm").read().splitlines()
    assert "WPNAV_SPEED 750" in lines and len(lines) > 90
    saved = dict(line.split() for line in open(save).read().splitlines())
    assert float(saved["WPNAV_SPEED"]) == 750.0  # persisted atomically on set
    assert rc == 0


def test_altitude_ramp_climbs_at_the_requested_rate(tmp_path):
    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "5")
    rows = altitude_ramp_and_stop(
        veh, port, str(tmp_path / "ramp.csv"), "--to", "15", "--rate", "1.0", timeout_s=90, wall_s=120
    )
    n, rate = climb_rate(rows, 5.0, 13.0)  # fit the climb rate between 5 m and 13 m
    assert n > 20
    assert rate == pytest.approx(1.0, rel=0.15)
    assert max(r["relative_alt_m"] for r in rows) < 15.8


def test_sigterm_stops_the_vehicle_cleanly():
    port = free_udp_port()
    veh = start_vehicle(port)
    assert "MAVLink on" in veh.stderr.readline()  # the vehicle is up and serving
    time.sleep(0.5)
    rc, err = stop(veh)
    assert rc == 0
    assert "stopped at t=" in err


def test_bad_endpoint_fails_at_start_with_a_clear_message():
    res = run_captured(module_argv("autopilot", "run", "--mavlink", "serial:/dev/nothing"), cwd=ROOT, timeout=30)
    assert res.returncode == 2
    assert "bad MAVLink endpoint 'serial:/dev/nothing'" in res.stderr


def test_two_ground_stations_on_two_links_both_see_the_vehicle():
    from pymavlink import mavutil

    p1, p2 = free_udp_port(), free_udp_port()
    veh = spawn_vehicle(f"udpout:127.0.0.1:{p1}", f"udpin:127.0.0.1:{p2}", speedup=1, duration_s=60, cwd=ROOT)
    a = mavutil.mavlink_connection(f"udpin:127.0.0.1:{p1}", source_system=255)
    b = mavutil.mavlink_connection(f"udpout:127.0.0.1:{p2}", source_system=254)
    try:
        assert a.wait_heartbeat(timeout=30) is not None  # start-up is slower on a loaded machine
        deadline = time.monotonic() + 10
        hb_b = None
        while hb_b is None and time.monotonic() < deadline:
            b.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            hb_b = b.recv_match(type="HEARTBEAT", blocking=True, timeout=1.0)
        assert hb_b is not None and hb_b.autopilot == mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
        b.mav.param_set_send(1, 1, b"LAND_SPEED", 70.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
        seen = None
        deadline = time.monotonic() + 10
        while seen is None and time.monotonic() < deadline:
            msg = a.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
            if msg is not None and msg.param_id == "LAND_SPEED":
                seen = msg
        assert seen is not None and seen.param_value == 70.0  # the other GCS hears the change
    finally:
        a.close()
        b.close()
        stop(veh)
