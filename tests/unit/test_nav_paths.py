"""Spline legs, the path tracker, loiter circles, ROI bearing, CONDITION_YAW and NAV_DELAY
times (pure geometry)."""

from __future__ import annotations

import math

import pytest

from autopilot import nav_paths as npth

PTS = [(0.0, 0.0, -10.0), (40.0, 0.0, -10.0), (40.0, 40.0, -15.0), (0.0, 40.0, -10.0)]


def chain(points):
    """Spline legs through every point, as AC_WPNav would set them up (stop at both ends)."""
    legs = []
    for i in range(len(points) - 1):
        prev = points[i - 1] if i > 0 else None
        nxt = points[i + 2] if i + 2 < len(points) else None
        v0, v1 = npth.spline_tangents(
            prev, points[i], points[i + 1], nxt, True, True, legs[-1].dest_tangent if legs else None
        )
        legs.append(npth.SplineLeg(points[i], points[i + 1], v0, v1))
    return legs


def test_spline_passes_through_the_points_with_continuous_tangent():
    legs = chain(PTS)
    for leg, a, b in zip(legs, PTS, PTS[1:]):
        assert leg.position_t(0.0) == pytest.approx(a)
        assert leg.position_t(1.0) == pytest.approx(b)
    for l1, l2 in zip(legs, legs[1:]):
        d1, d2 = l1.derivative_t(1.0), l2.derivative_t(0.0)
        cos = sum(x * y for x, y in zip(d1, d2)) / (math.dist(d1, (0, 0, 0)) * math.dist(d2, (0, 0, 0)))
        assert cos == pytest.approx(1.0, abs=1e-9)  # same direction at the waypoint: C1


def test_spline_is_not_the_polyline():
    leg = chain(PTS)[1]  # the middle leg bulges outwards
    mid = leg.position_t(0.5)
    # distance of the curve's midpoint from the chord (40,0)-(40,40): a polyline would give 0
    assert abs(mid[1] - 20.0) < 1.0 and mid[0] > 44.0
    assert leg.length > 40.5
    # the heading changes smoothly: no sample-to-sample jump above 10 degrees
    hs = [math.atan2(*reversed(leg.sample(s)[1][:2])) for s in [k * leg.length / 50 for k in range(51)]]
    assert max(abs(math.remainder(b - a, 2 * math.pi)) for a, b in zip(hs, hs[1:])) < math.radians(10)


def test_tangents_are_limited_so_the_leg_cannot_loop():
    leg = npth.SplineLeg((0, 0, 0), (10, 0, 0), (0, 500, 0), (0, -500, 0))
    assert math.dist(leg.v0, (0, 0, 0)) + math.dist(leg.v1, (0, 0, 0)) == pytest.approx(40.0)


def test_tracker_reaches_the_end_within_speed_and_curve_limits():
    leg = chain(PTS)[1]
    tr = npth.PathTracker(leg, npth.TrackLimits(5.0, 2.5, 3.0), start_speed_mps=0.0)
    vmax, t = 0.0, 0.0
    while not tr.done and t < 60:
        p, v = tr.step(0.01)
        vmax = max(vmax, math.hypot(*v[:2]))
        t += 0.01
    assert tr.done
    assert vmax <= 5.0 + 1e-9
    assert 40.5 / 5.0 < t < 25.0
    assert p == pytest.approx(PTS[2])


def test_straight_leg_samples():
    leg = npth.StraightLeg((0, 0, 0), (30, 40, 0))
    assert leg.length == 50
    p, u, k = leg.sample(25)
    assert p == pytest.approx((15, 20, 0)) and u == pytest.approx((0.6, 0.8, 0)) and k == 0


def test_loiter_circle_radius_turn_count_direction_and_yaw():
    c = npth.LoiterCircle(
        (100.0, 0.0),
        20.0,
        2,
        ccw=False,
        vehicle_ne=(100.0, -50.0),
        rate_max_rads=math.radians(20),
        speed_max_mps=5.0,
        accel_max_mps2=2.5,
    )
    assert c.start_point() == pytest.approx((100.0, -20.0))  # the edge nearest the vehicle
    assert c.omega_max == pytest.approx(5.0 / 20.0)
    angles, t = [], 0.0
    while not c.done:
        pos, vel, yaw = c.step(0.02)
        assert math.hypot(pos[0] - 100, pos[1]) == pytest.approx(20.0)
        assert yaw == pytest.approx(npth.bearing(pos, (100.0, 0.0)))
        angles.append(c.angle)
        t += 0.02
    assert c.angle_total == pytest.approx(4 * math.pi)
    assert t == pytest.approx(4 * math.pi / 0.25, rel=0.05)
    # clockwise from above: from due west of the centre the vehicle moves north first
    assert angles[0] == pytest.approx(-math.pi / 2, abs=0.01) and angles[5] > angles[0]
    pos0 = c.start_point()
    c2 = npth.LoiterCircle(
        (100.0, 0.0), 20.0, 1, ccw=True, vehicle_ne=(100.0, -50.0), rate_max_rads=1, speed_max_mps=5, accel_max_mps2=2.5
    )
    for _ in range(50):
        p2, _v, _y = c2.step(0.02)
    p1 = npth.LoiterCircle(
        (100.0, 0.0),
        20.0,
        1,
        ccw=False,
        vehicle_ne=(100.0, -50.0),
        rate_max_rads=1,
        speed_max_mps=5,
        accel_max_mps2=2.5,
    )
    for _ in range(50):
        q, _v, _y = p1.step(0.02)
    assert q[0] > pos0[0] > p2[0]  # cw goes north from the west side, ccw south


def test_bearing_for_roi():
    assert npth.bearing((0, 0), (10, 0)) == pytest.approx(0.0)
    assert npth.bearing((0, 0), (0, 10)) == pytest.approx(math.pi / 2)
    assert npth.bearing((0, 0), (-10, -10)) == pytest.approx(-3 * math.pi / 4)


@pytest.mark.parametrize(
    "start,angle,direction,relative,turn",
    [
        (0, 90, 0, False, 90),
        (0, 270, 0, False, -90),
        (0, 270, 1, False, 270),
        (0, 90, -1, False, -270),
        (10, 30, 0, True, 30),
        (10, 30, -1, True, -30),
    ],
)
def test_condition_yaw_directions(start, angle, direction, relative, turn):
    y = npth.YawSlew(math.radians(start), angle, 30.0, direction, relative, 60.0)
    assert math.degrees(y.turn) == pytest.approx(turn)
    t, yaw = 0.0, math.radians(start)
    while not y.reached(yaw):
        yaw = y.step(0.1)
        t += 0.1
    assert t == pytest.approx(abs(turn) / 30.0, abs=0.11)


def test_nav_delay_time_of_day():
    assert npth.seconds_until_utc(3600 * 10, 10, 30, 0) == 1800
    assert npth.seconds_until_utc(3600 * 10 + 1, 10, 0, 0) == 86399
    assert npth.seconds_until_utc(86400 * 3 + 60, 0, 2, 0) == 60
    assert npth.seconds_until_utc(3600 * 5 + 50 * 60, -1, 10, 0) == 20 * 60
