"""The airship end to end on loopback UDP: `python -m autopilot run --plant airship` in its own
process, the real gcs_tools client (pymavlink) in another, at speedup 40. The altitude-profile
mission under both laws, the seed's gentle climb through `gcs_tools altitude-ramp`, and a gust
triggered in flight through SIM_ parameters."""

from __future__ import annotations

import os
import time

import pytest
from test_udp_flights import (
    altitude_ramp_and_stop,
    climb_rate,
    fly_mission_and_stop,
    free_udp_port,
    gcs,
    read_track,
    start_vehicle,
    stop,
)

from autopilot.frames import geodetic_to_ne
from gcs_tools.waypoints import load_wpl

pytestmark = pytest.mark.e2e

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MISSION = os.path.join(ROOT, "missions", "airship_altitude_profile.waypoints")
SPEEDUP = 40


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_altitude_profile_mission_over_udp(tmp_path, controller):
    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "3", "--controller", controller, plant="airship", speedup=SPEEDUP)
    track_csv = str(tmp_path / "track.csv")
    res, rc, err = fly_mission_and_stop(veh, port, MISSION, track_csv)
    assert rc == 0, err
    assert "reached items 1,2,3,5,6" in res.stdout
    items = load_wpl(MISSION)
    home = (items[0].lat, items[0].lon)
    rows = read_track(track_csv)
    pts = [(geodetic_to_ne(home[0], home[1], r["lat_deg"], r["lon_deg"]), r["relative_alt_m"]) for r in rows]
    assert max(abs(p[0][1]) for p in pts) < 1.0  # it never leaves the track (north)
    for it in items:
        if it.command == 16 and it.seq > 0:
            n = geodetic_to_ne(home[0], home[1], it.lat, it.lon)[0]
            alt = min(pts, key=lambda p: abs(p[0][0] - n))[1]
            print(f"{controller}: item {it.seq} at {n:.0f} m: {alt:.2f} m (wants {it.alt:g})")
            assert alt == pytest.approx(it.alt, abs=1.5)
    assert max(p[1] for p in pts) < 22.0


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_altitude_ramp_drives_the_seeds_gentle_climb(tmp_path, controller):
    """Under both laws (the LQR with its reference feed-forward, LQR_REF_FF 1, the default)."""
    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "4", "--controller", controller, plant="airship", speedup=SPEEDUP)
    # the LQR comes in slower (jerk-limited reference): held 15 s, so an overshoot after it
    # first reaches the band would be recorded
    hold = ("--hold", "15") if controller == "lqr" else ()
    rows = altitude_ramp_and_stop(
        veh, port, str(tmp_path / "ramp.csv"), "--to", "10", "--rate", "0.5", *hold, timeout_s=50, wall_s=55
    )
    # from 5 m: from the ground the airship, speeding up to cruise, leaps ahead of the shaped
    # reference to about 3.5 m and waits for it there (docs/airship.md), which 2-8 m would average in
    n, rate = climb_rate(rows, 5.0, 9.0)
    assert n > 20
    assert rate == pytest.approx(0.5, rel=0.15)
    top = max(r["relative_alt_m"] for r in rows)
    print(f"{controller} gentle climb over UDP: {rate:.3f} m/s between 5 and 9 m, highest {top:.2f} m")
    assert top < 10.5  # shaped (the default): under 0.5 m over


def test_a_gust_triggered_over_udp_lifts_and_releases_the_airship(tmp_path):
    from pymavlink import mavutil

    port = free_udp_port()
    veh = start_vehicle(port, "--seed", "5", plant="airship", speedup=SPEEDUP)
    try:
        res = gcs(port, "altitude-ramp", "--to", "10", "--rate", "1.0", "--hold", "10", "--timeout", "30", timeout=35)
        assert res.returncode == 0, res.stdout + res.stderr
        link = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
        assert link.wait_heartbeat(timeout=30) is not None  # start-up is slower on a loaded machine
        for name, value in (("SIM_GUST_Z", 2.0), ("SIM_GUST_X", 0.0), ("SIM_GUST_DUR", 5.0), ("SIM_GUST_START", 1)):
            link.mav.param_set_send(1, 1, name.encode(), value, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
        alts, start_vals = [], []
        t_end = time.monotonic() + 15.0
        while time.monotonic() < t_end and not (alts and alts[-1][0] - alts[0][0] > 60.0):
            msg = link.recv_match(type=["GLOBAL_POSITION_INT", "PARAM_VALUE"], blocking=True, timeout=1.0)
            if msg is None:
                continue
            if msg.get_type() == "PARAM_VALUE" and msg.param_id == "SIM_GUST_START":
                start_vals.append(msg.param_value)
            elif msg.get_type() == "GLOBAL_POSITION_INT":
                alts.append((msg.time_boot_ms / 1000.0, msg.relative_alt / 1000.0))
        link.close()
    finally:
        rc, err = stop(veh)
    assert rc == 0, err
    assert 1.0 in start_vals  # the trigger was accepted
    assert alts[-1][0] - alts[0][0] > 60.0  # 60 s of vehicle time watched
    assert abs(alts[0][1] - 10.0) < 0.5  # settled (10 s held) when the gust starts
    dev = max(abs(a - 10.0) for _t, a in alts)
    assert dev > 3.0  # the 2 m/s vertical gust moved it (PID: ~8 m)
    assert abs(alts[-1][1] - 10.0) < 0.5  # and it came back
