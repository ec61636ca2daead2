"""NAV_WAYPOINT pass-through on the quadcopter, in simulated time: a waypoint with no hold time
followed by another is flown through without stopping (ArduCopter's AC_WPNav "fast"
waypoints, corners rounded by blending the two legs); a hold time > 0 stops and waits there;
WP_PASS_THRU 0 stops at every waypoint (how this emulator's reference flights were flown)."""

from __future__ import annotations

import math

import pytest
from support import Harness
from test_mission_commands import fly, mission, reached, start_auto

from autopilot import mission_commands as mc

CORNER = (40.0, 40.0)


def corner_flight(hold_s: float = 0.0, pass_thru: int = 1):
    """North 40 m, east 40 m (the corner, holding hold_s), south 40 m; the track past item 1."""
    h = Harness(seed=43).wait_home()
    h.c.params.set("WP_PASS_THRU", pass_thru)
    rows = [(mc.NAV_WAYPOINT, 40, 0), (mc.NAV_WAYPOINT, *CORNER, hold_s), (mc.NAV_WAYPOINT, 0, 40)]
    assert mission(h, *rows).type == 0
    start_auto(h)
    fly(h, 60, until=lambda: 1 in reached(h))
    track = fly(h, 120, until=lambda: 3 in reached(h))
    assert reached(h)[:3] == [1, 2, 3]
    return track


def speeds_near(track, point, within_m):
    return [
        math.hypot(b[1] - a[1], b[2] - a[2]) / (b[0] - a[0])
        for a, b in zip(track, track[1:])
        if math.hypot(a[1] - point[0], a[2] - point[1]) < within_m
    ]


def corner_metrics(track):
    return (
        min(math.hypot(t[1] - CORNER[0], t[2] - CORNER[1]) for t in track),
        min(speeds_near(track, CORNER, 6.0)),
        track[-1][0] - track[0][0],
    )


@pytest.fixture(scope="module")
def flights():
    return {"through": corner_flight(), "hold": corner_flight(hold_s=3.0), "stop": corner_flight(pass_thru=0)}


def test_a_hold0_waypoint_is_flown_through_with_a_rounded_corner(flights):
    miss, v_min, duration = corner_metrics(flights["through"])
    # it does not stop near the corner (the stopping flights drop below 0.5 m/s there)
    assert v_min > 2.0
    # the corner is rounded: passed at a few metres, not over the point, nor far off
    assert 1.0 < miss < 5.0
    # and the legs stay straight away from the corner (within 0.75 m of their lines)
    leg = [t for t in flights["through"] if 5.0 < t[2] < 30.0 and t[1] > 30.0]
    assert leg and max(abs(t[1] - CORNER[0]) for t in leg) < 0.75
    back = [t for t in flights["through"] if 10.0 < t[1] < 30.0 and t[2] > 30.0]
    assert back and max(abs(t[2] - CORNER[1]) for t in back) < 0.75
    # faster than stopping there
    assert duration < corner_metrics(flights["stop"])[2] - 2.0


def test_a_hold_time_stops_at_the_waypoint_and_waits(flights):
    track = flights["hold"]
    miss, v_min, _ = corner_metrics(track)
    assert miss < 1.0 and v_min < 0.3
    # at the corner (within 1 m) for at least the hold time
    there = [t[0] for t in track if math.hypot(t[1] - CORNER[0], t[2] - CORNER[1]) < 1.0]
    assert there[-1] - there[0] >= 3.0


def test_pass_thru_0_stops_at_every_waypoint(flights):
    miss, v_min, _ = corner_metrics(flights["stop"])
    assert miss < 1.0 and v_min < 0.5
