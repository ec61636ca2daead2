"""End to end on loopback UDP: a QGroundControl-style .plan with a geofence and a rally point,
flown by the real gcs_tools client (pymavlink) against the vehicle process. The mission's
second waypoint lies 30 m past the fence on purpose: the vehicle breaches it, FENCE_ACTION 1
sends it to RTL, RTL goes to the rally point (nearer than home) and lands there."""

from __future__ import annotations

import math
import os

import pytest
from pymavlink import mavutil
from test_udp_flights import MISSIONS, gcs, read_track, start_vehicle, stop

from autopilot.frames import geodetic_to_ne
from autopilot.sitl.pytest_plugin import free_udp_port
from formats.plan import load_plan

pytestmark = pytest.mark.e2e
PLAN = os.path.join(MISSIONS, "quad_fence_rally.plan")


def tlog_messages(path):
    log = mavutil.mavlink_connection(path, dialect="ardupilotmega")
    out = []
    while (msg := log.recv_match(type=["STATUSTEXT", "FENCE_STATUS", "HEARTBEAT"])) is not None:
        out.append(msg)
    return out


def test_plan_with_fence_breach_returns_to_the_rally_point(tmp_path):
    port = free_udp_port()
    tlog = str(tmp_path / "vehicle.tlog")
    veh = start_vehicle(port, "--seed", "7", "--tlog", tlog)
    track_csv = str(tmp_path / "track.csv")
    try:
        res = gcs(port, "fly-mission", PLAN, "--track-csv", track_csv, "--timeout", "110", timeout=140)
        down = gcs(port, "mission", "download", str(tmp_path / "back.plan"), "--timeout", "20", timeout=40)
    finally:
        rc, err = stop(veh)
    assert res.returncode == 0, f"fly-mission failed:\n{res.stdout}\n{res.stderr}\nvehicle:\n{err[-2000:]}"
    assert "uploaded 4 fence items and 1 rally points" in res.stdout
    assert rc == 0, err
    plan = load_plan(PLAN)
    home = (plan.mission[0].lat_deg, plan.mission[0].lon_deg)
    rally = geodetic_to_ne(home[0], home[1], plan.rally[0].lat_deg, plan.rally[0].lon_deg)
    track = read_track(track_csv)
    pts = [geodetic_to_ne(home[0], home[1], r["lat_deg"], r["lon_deg"]) for r in track]
    # it went past the fence's north edge (n = 60 m), but not far, and never near the 90 m waypoint
    north = max(p[0] for p in pts)
    assert 60.0 < north < 72.0
    # and came down at the rally point, not at home
    last = pts[-1]
    assert math.hypot(last[0] - rally[0], last[1] - rally[1]) < 2.5
    assert math.hypot(last[0], last[1]) > 30.0
    msgs = tlog_messages(tlog)
    texts = [m.text for m in msgs if m.get_type() == "STATUSTEXT"]
    assert "Polygon fence breached" in texts and "RTL to rally point 1" in texts
    statuses = [m for m in msgs if m.get_type() == "FENCE_STATUS"]
    assert statuses and statuses[0].breach_status == 0
    assert any(s.breach_status == 1 and s.breach_type == mavutil.mavlink.FENCE_BREACH_BOUNDARY for s in statuses)
    modes = [m.custom_mode for m in msgs if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1]
    assert 3 in modes and 6 in modes and modes.index(6) > modes.index(3)  # AUTO, then RTL
    # the plan comes back: mission, fence and rally point
    assert down.returncode == 0, down.stderr
    back = load_plan(tmp_path / "back.plan")
    assert [i.command for i in back.fence] == [5001] * 4 and len(back.rally) == 1
    assert [i.command for i in back.mission[1:]] == [i.command for i in plan.mission[1:]]
