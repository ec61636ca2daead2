"""DORA end to end on loopback UDP: the vehicle process (`--plant dora`) and the real
gcs_tools client / pymavlink in other processes. Flies missions/dora_three_hover_points.waypoints
(three NAV_LOITER_TIME hover points 20 m apart at 10 m, then RTL) and checks that GPS_RAW_INT
carries the seed's 12-bit quantised fix."""

from __future__ import annotations

import csv
import math
import os
import time

import pytest
from test_udp_flights import fly_mission_and_stop, free_udp_port, start_vehicle, stop

from autopilot.frames import geodetic_to_ne
from gcs_tools.waypoints import load_wpl

pytestmark = pytest.mark.e2e

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MISSION = os.path.join(ROOT, "missions", "dora_three_hover_points.waypoints")
SPEEDUP = 10
HOME = (-35.363262, 149.165237)
# WPNAV_RADIUS is 5 m: a hover point counts as reached inside it. Measured closest approach of
# the GCS-reported position (seed 1): 3.3, 2.0 and 1.0 m.
PASS_RADIUS_M = 5.0
GPS_LSB_M = 2048.0 / 4096


def test_dora_flies_three_hover_points_over_udp(tmp_path):
    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "1", plant="dora")
    track_csv = str(tmp_path / "track.csv")
    res, rc, err = fly_mission_and_stop(veh, port, MISSION, track_csv)
    assert rc == 0, err
    assert "MAV_TYPE_AIRSHIP" in res.stdout
    for seq in (1, 2, 3):
        assert f"Reached command #{seq}" in res.stdout
    assert "mission complete" in res.stdout
    items = load_wpl(MISSION)
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(track_csv))]
    assert len(rows) > 100
    for it in items[1:4]:
        b = geodetic_to_ne(HOME[0], HOME[1], it.lat, it.lon)
        pts = [
            geodetic_to_ne(HOME[0], HOME[1], r["lat_deg"], r["lon_deg"])
            for r in rows
            if int(r["mission_seq"]) == it.seq
        ]
        closest = min(math.hypot(p[0] - b[0], p[1] - b[1]) for p in pts)
        assert closest < PASS_RADIUS_M, f"hover point {it.seq} passed at {closest:.1f} m"
        # it held there at 10 m for the item's 10 s
        held = [r for r in rows if int(r["mission_seq"]) == it.seq and abs(r["relative_alt_m"] - 10.0) < 1.0]
        assert held and (held[-1]["time_boot_ms"] - held[0]["time_boot_ms"]) / 1000.0 >= 10.0
    assert max(r["relative_alt_m"] for r in rows) < 11.5
    assert rows[-1]["relative_alt_m"] < 0.5  # RTL landed it


def test_gps_raw_int_carries_the_quantised_fix():
    from pymavlink import mavutil

    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "2", plant="dora")
    link = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    try:
        assert link.wait_heartbeat(timeout=30) is not None  # start-up is slower on a loaded machine
        assert link.messages["HEARTBEAT"].type == mavutil.mavlink.MAV_TYPE_AIRSHIP
        fixes = []
        deadline = time.monotonic() + 15
        while len(fixes) < 6 and time.monotonic() < deadline:
            link.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            msg = link.recv_match(type="GPS_RAW_INT", blocking=True, timeout=1.0)
            if msg is not None and msg.fix_type >= 3 and (not fixes or msg.time_usec != fixes[-1].time_usec):
                fixes.append(msg)
    finally:
        link.close()
        stop(veh)
    assert len(fixes) >= 6
    for f in fixes:
        n, e = geodetic_to_ne(HOME[0], HOME[1], f.lat * 1e-7, f.lon * 1e-7)
        for v in (n, e):  # on the 0.5 m grid of the 12-bit quantiser
            assert abs(v / GPS_LSB_M - round(v / GPS_LSB_M)) < 0.05, f"{v} m is not a quantiser level"
        assert f.satellites_visible == 6 and f.eph == 568  # seed's 6 satellites, 5.69 m
    steps = [b.time_usec - a.time_usec for a, b in zip(fixes, fixes[1:])]
    assert all(s == 1_000_000 for s in steps)  # one fix per simulated second
