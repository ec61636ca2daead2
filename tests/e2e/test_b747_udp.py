"""End to end on loopback UDP: `python -m autopilot run --plant b747` and the real gcs_tools
client (pymavlink) in separate processes. fly-mission uploads missions/b747_cruise_circuit,
switches the airborne 747 to AUTO (no takeoff) and returns when the last item is reached; the
flown path (GLOBAL_POSITION_INT as the GCS records it) is checked against the waypoints."""

from __future__ import annotations

import math
import os

import pytest
from test_udp_flights import fly_mission_and_stop, free_udp_port, start_vehicle

from autopilot.frames import geodetic_to_ne
from gcs_tools.track import load_track_csv
from gcs_tools.waypoints import load_wpl

pytestmark = pytest.mark.e2e

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MISSION = os.path.join(ROOT, "missions", "b747_cruise_circuit.waypoints")
SPEEDUP = 60  # the circuit is 450-600 s of flight; ~10 s of wall time
# Each waypoint is reached inside WP_RADIUS (1000 m) or past its finish line; the last one is
# left as soon as it is reached (the mission ends, RTL turns for home), so its closest approach
# is close to WP_RADIUS itself. The intermediate corners, where L1 cuts inside the turn, were
# passed at 24 / 40 / 52 m by LQR here (the GCS-recorded track, seed 1); in-process (seed 3)
# LQR 24 / 37 / 56 m, pole placement 28 / 37 / 59 m, the PID cascade 138 / 148 / 178 m. Before
# the turn-entry reference model (B7_REF_WN = 0) LQR passed at up to 401 m and this bound was 600 m.
LAST_PASS_RADIUS_M = 1100.0  # WP_RADIUS plus the flight between two GLOBAL_POSITION_INT samples
CORNER_PASS_RADIUS_M = 150.0


@pytest.mark.parametrize("controller", ["lqr"])  # the PID cascade flies it too (same bounds); one run keeps
def test_fly_mission_over_udp_passes_every_waypoint(tmp_path, controller):  # the suite fast
    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "1", "--controller", controller, plant="b747", speedup=SPEEDUP, duration_s=1500)
    track_csv = str(tmp_path / "track.csv")
    res, rc, err = fly_mission_and_stop(veh, port, MISSION, track_csv)
    assert "no takeoff" in res.stdout and "mission complete" in res.stdout
    items = load_wpl(MISSION)
    home = (items[0].lat, items[0].lon)
    track = load_track_csv(track_csv)
    assert len(track) > 100
    pts = [geodetic_to_ne(home[0], home[1], r["lat_deg"], r["lon_deg"]) for r in track]
    closest = []
    for it in items[1:]:
        w = geodetic_to_ne(home[0], home[1], it.lat, it.lon)
        closest.append(min(math.hypot(p[0] - w[0], p[1] - w[1]) for p in pts))
    print(f"b747 {controller}: closest approach per waypoint {[round(c) for c in closest]} m")
    assert all(c < CORNER_PASS_RADIUS_M for c in closest[:-1]), closest
    assert closest[-1] < LAST_PASS_RADIUS_M, closest
    # altitude never left the flight condition's (held): relative altitude 0
    assert max(abs(r["relative_alt_m"]) for r in track) < 1.0
