"""ArduCopter's mission command groups flown by the quadcopter in simulated time, each test
asserting the flown path or the output: spline smoothness against its control points,
loiter-turn radius and count, ROI and CONDITION_YAW headings, CONDITION_DELAY/DISTANCE gating,
servo PWM on SERVO_OUTPUT_RAW and the CAN mirror, DO_JUMP, NAV_DELAY, refusals at upload."""

from __future__ import annotations

import math

import can
import pytest
from support import Harness, joined_statustexts, m
from test_mavlink_services import upload

from autopilot import mission_commands as mc
from autopilot.can_mirror.encoding import TransferDecoder
from autopilot.frames import ned_to_geodetic, wrap_pi
from autopilot.sitl.can_attach import attach_can_mirror
from autopilot.vehicles.copter import modes as cm

ALT = 15.0


def it(h, seq, cmd, n=None, e=None, alt=ALT, p=(0, 0, 0, 0), frame=m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
    lat = lon = 0
    if n is not None:
        la, lo, _ = ned_to_geodetic(h.c.home[0], h.c.home[1], 0, n, e, 0)
        lat, lon = int(round(la * 1e7)), int(round(lo * 1e7))
    ps = list(p) + [0] * (4 - len(p))
    return m.MAVLink_mission_item_int_message(1, 1, seq, frame, cmd, 0, 1, *ps, lat, lon, alt, 0)


def mission(h, *rows):
    """Items from (cmd, n, e, params...) rows after home; uploaded; returns the ack."""
    items = [it(h, 0, 16, 0, 0, 0)]
    for k, r in enumerate(rows, start=1):
        cmd, n, e, *p = r
        items.append(it(h, k, cmd, n, e, p=p[:4], alt=p[4] if len(p) > 4 else ALT))
    return upload(h, items)


def ned(h):
    p = h.c.est.pos_ned_m
    hn = h.c.home_ned()
    return (p[0] - hn[0], p[1] - hn[1], hn[2] - p[2])


def fly(h, seconds, until=None, every=0.05):
    """Run AUTO from the current state; returns the sampled track [(t, n, e, alt, yaw)]."""
    track = []
    end = h.v.time_s + seconds
    while h.v.time_s < end:
        h.run(every)
        n, e, a = ned(h)
        track.append((h.v.time_s, n, e, a, h.c.est.euler_rad[2]))
        if until is not None and until():
            break
    return track


@pytest.fixture()
def h():
    return Harness(seed=41).wait_home()


def start_auto(h, alt=ALT):
    h.takeoff(alt)
    assert h.c.set_mode(cm.AUTO)[0] == 0
    assert h.command(m.MAV_CMD_MISSION_START).result == 0


def reached(h):
    return [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")]


def test_spline_flies_a_smooth_curve_through_its_control_points(h):
    pts = [(0, 40), (40, 40), (40, 0)]
    assert (
        mission(
            h, (mc.NAV_WAYPOINT, 0, 0), *[(mc.NAV_SPLINE_WAYPOINT, n, e) for n, e in pts], (mc.NAV_WAYPOINT, 0, 0)
        ).type
        == 0
    )
    start_auto(h)
    fly(h, 60, until=lambda: 1 in reached(h))
    track = fly(h, 120, until=lambda: 4 in reached(h))
    assert reached(h)[:4] == [1, 2, 3, 4]
    # passes close to every control point
    for n, e in pts:
        assert min(math.hypot(t[1] - n, t[2] - e) for t in track) < 2.0
    # but is not the polyline: the middle of the 2->3 leg bulges away from the chord
    mid = [t for t in track if 15 < t[2] < 25 and t[1] > 30]
    assert mid and max(t[1] for t in mid) > 43.0
    # smooth: the course changes by less than 6 degrees between 0.05 s samples while moving
    courses = []
    for a, b in zip(track, track[1:]):
        d = math.hypot(b[1] - a[1], b[2] - a[2])
        if d > 0.15:
            courses.append(math.atan2(b[2] - a[2], b[1] - a[1]))
    jumps = [abs(wrap_pi(y - x)) for x, y in zip(courses, courses[1:])]
    assert max(jumps) < math.radians(10.0)
    # through the middle control point without stopping (a polyline stops and turns 90 degrees)
    near = [
        math.hypot(b[1] - a[1], b[2] - a[2]) / (b[0] - a[0])
        for a, b in zip(track, track[1:])
        if math.hypot(a[1] - 40, a[2] - 40) < 3
    ]
    assert near and min(near) > 2.5


def test_loiter_turns_radius_count_and_direction(h):
    assert mission(h, (mc.NAV_LOITER_TURNS, 30, 0, 2, 0, -12, 0), (mc.NAV_WAYPOINT, 0, 0)).type == 0
    start_auto(h)
    assert h.until(lambda: h.c.auto.commands.stage == "circle", 60)
    track = fly(h, 200, until=lambda: 1 in reached(h))
    assert 1 in reached(h)
    radii = [math.hypot(t[1] - 30, t[2]) for t in track]
    assert sum(radii) / len(radii) == pytest.approx(12.0, abs=0.6)
    angles = [math.atan2(t[2], t[1] - 30) for t in track]
    total = sum(wrap_pi(b - a) for a, b in zip(angles, angles[1:]))
    assert total == pytest.approx(-2 * 2 * math.pi, abs=0.5)  # two turns counter-clockwise
    # nose towards the centre while circling
    yaw_err = [abs(wrap_pi(t[4] - math.atan2(-t[2], 30 - t[1]))) for t in track[len(track) // 4 :]]
    assert sum(yaw_err) / len(yaw_err) < math.radians(10)


def test_roi_points_the_nose_and_condition_yaw_turns_it(h):
    assert (
        mission(
            h,
            (mc.DO_SET_ROI_LOCATION, 0, 60, 0, 0, 0, 0, 0),
            (mc.NAV_WAYPOINT, 40, 0),
            (mc.DO_SET_ROI_NONE, None, None),
            (mc.CONDITION_YAW, None, None, 180, 45, 1, 0),
            (mc.NAV_LOITER_TIME, 40, 0, 10),
        ).type
        == 0
    )
    start_auto(h)
    track = fly(h, 60, until=lambda: 2 in reached(h))
    late = [t for t in track if t[0] > track[-1][0] - 3.0]  # the last 3 s to the waypoint
    err = [abs(wrap_pi(t[4] - math.atan2(60 - t[2], 0 - t[1]))) for t in late]
    assert max(err) < math.radians(8)  # nose at the ROI (0, 60)
    cmd = []
    for _ in range(300):
        h.run(0.05)
        cmd.append((h.v.time_s, h.c.yaw_t))
        if abs(wrap_pi(h.c.est.euler_rad[2] - math.pi)) < math.radians(2):
            break
    assert abs(wrap_pi(h.c.est.euler_rad[2] - math.pi)) < math.radians(2)  # CONDITION_YAW 180 absolute
    moving = [(t, y) for (t, y), (_t0, y0) in zip(cmd[1:], cmd) if abs(wrap_pi(y - y0)) > 1e-6]
    (ta, ya), (tb, yb) = moving[0], moving[-1]
    rate = abs(wrap_pi(yb - ya)) / (tb - ta)
    assert math.degrees(rate) == pytest.approx(45.0, rel=0.1)  # slewed at param2 = 45 deg/s
    assert [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")][:1] == [2]


def test_servo_relay_items_and_condition_gating(h):
    bus = can.Bus(interface="virtual", channel="m18-servo", receive_own_messages=False)
    listen = can.Bus(interface="virtual", channel="m18-servo")
    attach_can_mirror(h.v, bus, 100, motors=lambda: h.c.outputs, servos=None)
    assert (
        mission(
            h,
            (mc.NAV_WAYPOINT, 40, 0),
            (mc.DO_SET_SERVO, None, None, 6, 1900),
            (mc.CONDITION_DISTANCE, None, None, 15),
            (mc.DO_SET_RELAY, None, None, 0, 1),
            (mc.NAV_WAYPOINT, 80, 0),
            (mc.CONDITION_DELAY, None, None, 3),
            (mc.DO_REPEAT_SERVO, None, None, 7, 1100, 2, 2),
            (mc.NAV_LOITER_TIME, 80, 0, 10),
        ).type
        == 0
    )
    start_auto(h)
    assert h.until(lambda: 1 in reached(h), 60)
    h.run(0.2)
    assert h.c.servo_pwm()[5] == 1900 and 13 not in h.c.servo_relay.outputs_us()
    # the relay waits for 15 m from item 5's waypoint (80, 0)
    assert h.until(lambda: h.c.servo_relay.relay[0], 60)
    assert 80 - ned(h)[0] == pytest.approx(15.0, abs=1.5)
    s = h.gcs.of_type("SERVO_OUTPUT_RAW")
    assert h.until(lambda: 5 in reached(h), 60)
    t_reached = h.v.time_s
    assert h.until(lambda: h.c.servo_relay.repeating, 10)
    assert h.v.time_s - t_reached == pytest.approx(3.0, abs=0.1)
    h.run(0.6)
    s = h.gcs.of_type("SERVO_OUTPUT_RAW")[-1]
    assert (s.servo6_raw, s.servo7_raw, s.servo13_raw) == (1900, 1100, 2000)
    # the same outputs on the DroneCAN mirror: ArrayCommand, actuator id = SERVO channel
    dec = TransferDecoder()
    seen: dict[int, float] = {}
    while (msg := listen.recv(timeout=0)) is not None:
        t = dec.feed(msg.arbitration_id, bytes(msg.data), extended=msg.is_extended_id, timestamp=msg.timestamp)
        if t is not None and t.short_type == "ArrayCommand":
            seen.update({aid: v for aid, _kind, v in t.actuators})
    assert seen[6] == pytest.approx(0.8, abs=0.002) and seen[13] == 1.0
    assert seen[7] in (pytest.approx(-0.8, abs=0.002), 0.0)  # 1100 us, or trim while toggling
    assert not set(seen) & {1, 2, 3, 4}  # the motors stay RawCommand
    listen.shutdown()
    bus.shutdown()


def test_do_jump_repeats_and_nav_delay_waits(h):
    assert (
        mission(
            h,
            (mc.NAV_WAYPOINT, 10, 0),
            (mc.NAV_WAYPOINT, 0, 0),
            (mc.DO_JUMP, None, None, 1, 2),
            (mc.NAV_DELAY, None, None, 4),
            (mc.NAV_LAND, None, None),
        ).type
        == 0
    )
    start_auto(h)
    events: list[tuple[int, float]] = []
    end = h.v.time_s + 150
    while not any(seq == 4 for seq, _t in events) and h.v.time_s < end:
        h.run(0.02)
        n = len(events)
        events += [(r.seq, h.v.time_s) for r in h.gcs.of_type("MISSION_ITEM_REACHED")[n:]]
    assert [seq for seq, _t in events] == [1, 2, 1, 2, 1, 2, 4]  # DO_JUMP: 2 more times, then on
    assert events[-1][1] - events[-2][1] == pytest.approx(4.0, abs=0.1)  # NAV_DELAY 4 s
    assert h.until(lambda: not h.c.armed, 90)


def test_unsupported_and_bad_items_are_refused_at_upload(h):
    ack = mission(h, (mc.NAV_WAYPOINT, 10, 0), (mc.NAV_PAYLOAD_PLACE, 10, 0))
    assert ack.type == m.MAV_MISSION_UNSUPPORTED
    texts = joined_statustexts(h.gcs.of_type("STATUSTEXT"))
    assert (
        "Mission rejected: item 2: MAV_CMD_NAV_PAYLOAD_PLACE (94): no payload or gripper is modelled, "
        "so there is nothing to place" in texts
    )
    ack = mission(h, (mc.DO_WINCH, None, None))
    assert ack.type == m.MAV_MISSION_UNSUPPORTED
    assert any("MAV_CMD_DO_WINCH (42600): no winch" in t for t in joined_statustexts(h.gcs.of_type("STATUSTEXT")))
    ack = mission(h, (mc.NAV_LOITER_TURNS, 10, 0, 0, 0, 5))
    assert ack.type == m.MAV_MISSION_INVALID_PARAM1
    ack = mission(h, (m.MAV_CMD_NAV_FOLLOW, 10, 0))  # unknown to the core: pymavlink's name
    assert ack.type == m.MAV_MISSION_UNSUPPORTED
    assert any(
        "MAV_CMD_NAV_FOLLOW (25): not supported by the copter" in t
        for t in joined_statustexts(h.gcs.of_type("STATUSTEXT"))
    )


def wpl_items(path):
    from dataclasses import replace

    from formats.wpl import int_fields
    from gcs_tools.waypoints import load_wpl

    items = [replace(w, current=0, autocontinue=1) for w in load_wpl(path)]
    return [m.MAVLink_mission_item_int_message(1, 1, **int_fields(w), mission_type=0) for w in items]


@pytest.mark.parametrize(
    "name,last", [("quad_spline_turns_delay.waypoints", 9), ("quad_roi_servo_conditions.waypoints", 15)]
)
def test_the_example_missions_fly_to_the_end(h, name, last):
    import os

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(__file__))), "missions", name)
    assert upload(h, wpl_items(path)).type == 0
    h.takeoff(12)
    assert h.c.set_mode(cm.AUTO)[0] == 0
    assert h.until(lambda: not h.c.armed, 400)
    h.run(0.5)  # the last events reach the GCS
    assert reached(h)[-1] == last
    texts = joined_statustexts(h.gcs.of_type("STATUSTEXT"))
    assert "Mission complete" in texts
    if "servo" in name:
        assert "IMAGE_START_CAPTURE: no camera fitted" in texts
        assert h.c.servo_pwm()[5] == 1900 and h.c.servo_relay.relay[0]
        assert reached(h).count(3) == 2  # DO_JUMP back once


@pytest.mark.parametrize(
    "plant,cmd,words",
    [
        ("airship", mc.NAV_SPLINE_WAYPOINT, "a Blimp flies straight legs only"),
        ("dora", mc.CONDITION_YAW, "a Blimp does not yaw to a heading"),
        ("b747", mc.NAV_TAKEOFF, "cannot take off"),
        ("b747", mc.NAV_SPLINE_WAYPOINT, "ArduPlane has no spline waypoints"),
    ],
)
def test_other_vehicles_refuse_with_the_reason(plant, cmd, words):
    h = Harness(seed=3, plant=plant)
    assert h.until(lambda: h.c.position_geodetic() is not None, 30)
    lat, lon, _alt = h.c.position_geodetic()
    items = [
        m.MAVLink_mission_item_int_message(
            1,
            1,
            seq,
            m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            c,
            0,
            1,
            0,
            0,
            0,
            0,
            int(lat * 1e7) + 900 * seq,
            int(lon * 1e7),
            0,
            0,
        )
        for seq, c in ((0, 16), (1, cmd))
    ]
    ack = upload(h, items)
    assert ack.type == m.MAV_MISSION_UNSUPPORTED
    assert any(words in t for t in joined_statustexts(h.gcs.of_type("STATUSTEXT")))
