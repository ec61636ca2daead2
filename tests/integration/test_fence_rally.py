"""Geofence and rally points on the quadcopter, in simulated time, through the MAVLink
services: mission types 1 and 2 uploaded and downloaded, the fence pre-arm check, a breach on
purpose answered by FENCE_ACTION (RTL to the rally point, where it lands), FENCE_STATUS,
the STATUSTEXTs, the capability bits; servo and relay commands in SERVO_OUTPUT_RAW."""

from __future__ import annotations

import math

import pytest
from support import Harness, m

from autopilot import geofence as gf
from autopilot.frames import geodetic_to_ne, ned_to_geodetic
from autopilot.vehicles.copter import modes as md


def fence_item(seq, cmd, lat, lon, p1, mtype=1):
    return m.MAVLink_mission_item_int_message(
        1,
        1,
        seq,
        m.MAV_FRAME_GLOBAL_INT,
        cmd,
        0,
        1,
        p1,
        0,
        0,
        0,
        int(round(lat * 1e7)),
        int(round(lon * 1e7)),
        0,
        mtype,
    )


def square(h, half_m, center=(0.0, 0.0), mtype=1, cmd=gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION):
    lat0, lon0, _ = h.c.home
    out = []
    for k, (dn, de) in enumerate([(-1, -1), (-1, 1), (1, 1), (1, -1)]):
        lat, lon, _ = ned_to_geodetic(lat0, lon0, 0, center[0] + dn * half_m, center[1] + de * half_m, 0)
        out.append(fence_item(k, cmd, lat, lon, 4))
    return out


def rally_item(h, seq, n, e, alt):
    lat0, lon0, _ = h.c.home
    lat, lon, _ = ned_to_geodetic(lat0, lon0, 0, n, e, 0)
    return m.MAVLink_mission_item_int_message(
        1,
        1,
        seq,
        m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        5100,
        0,
        1,
        0,
        0,
        0,
        0,
        int(round(lat * 1e7)),
        int(round(lon * 1e7)),
        alt,
        2,
    )


def upload_typed(h, items, mtype):
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_count_message(1, 1, len(items), mtype))
    answered = set()
    for _ in range(250):
        h.run(0.02)
        for req in h.gcs.of_type("MISSION_REQUEST"):
            if req.mission_type == mtype and req.seq not in answered:
                answered.add(req.seq)
                h.gcs.send(items[req.seq])
        acks = [a for a in h.gcs.of_type("MISSION_ACK") if a.mission_type == mtype]
        if acks:
            return acks[-1]
    raise AssertionError("no MISSION_ACK")


def download_typed(h, mtype):
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_request_list_message(1, 1, mtype))
    h.run(0.1)
    n = [c for c in h.gcs.of_type("MISSION_COUNT") if c.mission_type == mtype][-1].count
    out = []
    for seq in range(n):
        h.gcs.send(m.MAVLink_mission_request_int_message(1, 1, seq, mtype))
        h.run(0.05)
        out.append([i for i in h.gcs.of_type("MISSION_ITEM_INT") if i.mission_type == mtype and i.seq == seq][-1])
    return out


@pytest.fixture()
def h():
    return Harness(seed=31).wait_home()


def test_fence_and_rally_upload_download_and_capabilities(h):
    fence = square(h, 60)
    assert upload_typed(h, fence, 1).type == m.MAV_MISSION_ACCEPTED
    assert "Fence: 1 polygons, 0 circles received" in h.statustexts()
    assert upload_typed(h, [rally_item(h, 0, 30, 30, 12)], 2).type == m.MAV_MISSION_ACCEPTED
    got = download_typed(h, 1)
    assert [(i.command, i.param1, i.x, i.y) for i in got] == [(f.command, 4.0, f.x, f.y) for f in fence]
    r = download_typed(h, 2)
    assert len(r) == 1 and r[0].command == 5100 and r[0].z == pytest.approx(12)
    assert h.c.params["FENCE_TOTAL"] == 4 and h.c.params["RALLY_TOTAL"] == 1
    # the flight plan (type 0) is untouched and still has only home
    assert len(h.c.mission_items) <= 1
    h.command(m.MAV_CMD_REQUEST_MESSAGE, m.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    caps = h.gcs.of_type("AUTOPILOT_VERSION")[-1].capabilities
    assert caps & m.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE and caps & m.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
    # a clear of type 1 empties the fence only
    h.gcs.send(m.MAVLink_mission_clear_all_message(1, 1, 1))
    h.run(0.1)
    assert download_typed(h, 1) == [] and len(download_typed(h, 2)) == 1


def test_incomplete_polygon_is_refused_and_old_fence_kept(h):
    assert upload_typed(h, square(h, 60), 1).type == m.MAV_MISSION_ACCEPTED
    bad = square(h, 30)[:3]  # vertex count 4, only 3 sent
    assert upload_typed(h, bad, 1).type == m.MAV_MISSION_INVALID
    assert any("polygon needs 4 points" in t for t in h.statustexts())
    assert len(download_typed(h, 1)) == 4
    wrong = [fence_item(0, 16, -35.36, 149.16, 0)]
    assert upload_typed(h, wrong, 1).type == m.MAV_MISSION_UNSUPPORTED


def test_prearm_refuses_outside_the_fence(h):
    assert upload_typed(h, square(h, 20, center=(200.0, 0.0)), 1).type == m.MAV_MISSION_ACCEPTED
    h.c.params.set("FENCE_ENABLE", 1, save=False)
    h.c.set_mode(md.GUIDED)
    ack = h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack.result == m.MAV_RESULT_FAILED
    assert "PreArm: vehicle outside fence" in h.statustexts()
    h.c.params.set("FENCE_ENABLE", 0, save=False)
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == m.MAV_RESULT_ACCEPTED


def test_breach_on_purpose_returns_to_the_rally_point_and_lands_there(h):
    assert upload_typed(h, square(h, 40), 1).type == m.MAV_MISSION_ACCEPTED
    assert upload_typed(h, [rally_item(h, 0, 25, -20, 12)], 2).type == m.MAV_MISSION_ACCEPTED
    assert h.command(m.MAV_CMD_DO_FENCE_ENABLE, 1).result == m.MAV_RESULT_ACCEPTED
    h.takeoff(10)
    assert h.gcs.of_type("FENCE_STATUS")[-1].breach_status == 0
    h.c.guided_position(80.0, 0.0, h.c.home_ned()[2] - 10.0)  # straight out through the north edge
    crossed_s = None
    while h.c.mode.number == md.GUIDED and h.v.time_s < 120:
        h.run(0.01)
        if crossed_s is None and h.c.est.pos_ned_m[0] - h.c.home_ned()[0] > 40.0:
            crossed_s = h.v.time_s
    assert h.c.mode.number == md.RTL
    detect_s = h.c.geofencing.last_breach_us * 1e-6
    assert crossed_s is not None and 0.0 <= detect_s - crossed_s <= 0.05  # 25 Hz check
    texts = h.statustexts()
    assert "Polygon fence breached" in texts and "RTL to rally point 1" in texts
    st = h.gcs.of_type("FENCE_STATUS")[-1]
    assert (st.breach_status, st.breach_count, st.breach_type) == (1, 1, m.FENCE_BREACH_BOUNDARY)
    assert st.breach_time == pytest.approx(detect_s * 1000, abs=1)
    assert h.until(lambda: not h.c.armed, 150)
    lat0, lon0, _ = h.c.home
    lat, lon, _ = h.c.position_geodetic()
    n, e = geodetic_to_ne(lat0, lon0, lat, lon)
    assert math.hypot(n - 25.0, e + 20.0) < 2.0  # landed at the rally point
    assert "Fence breach cleared" in h.statustexts() or h.c.geofencing.fence.breaches == 0


def test_fence_action_land_and_report_only(h):
    assert upload_typed(h, square(h, 30), 1).type == m.MAV_MISSION_ACCEPTED
    h.c.params.set("FENCE_ENABLE", 1, save=False)
    h.c.params.set("FENCE_ACTION", gf.REPORT_ONLY, save=False)
    h.takeoff(8)
    h.c.guided_position(50.0, 0.0, h.c.home_ned()[2] - 8.0)
    assert h.until(lambda: h.c.geofencing.fence.breaches, 40)
    h.run(1.0)
    assert h.c.mode.number == md.GUIDED  # report only
    h.c.params.set("FENCE_ACTION", gf.ALWAYS_LAND, save=False)
    h.c.guided_position(0.0, 0.0, h.c.home_ned()[2] - 8.0)
    assert h.until(lambda: not h.c.geofencing.fence.breaches, 40)
    h.c.guided_position(0.0, 50.0, h.c.home_ned()[2] - 8.0)
    assert h.until(lambda: h.c.mode.number == md.LAND, 40)


def test_servo_and_relay_commands_show_in_servo_output_raw(h):
    assert h.command(m.MAV_CMD_DO_SET_SERVO, 6, 1900).result == m.MAV_RESULT_ACCEPTED
    ack = h.command(m.MAV_CMD_DO_SET_SERVO, 2, 1900)
    assert ack.result == m.MAV_RESULT_FAILED
    assert "ServoRelayEvent: Channel 2 is already in use" in h.statustexts()
    assert h.command(m.MAV_CMD_DO_SET_RELAY, 1, 1).result == m.MAV_RESULT_ACCEPTED
    h.run(1.0)
    s = h.gcs.of_type("SERVO_OUTPUT_RAW")[-1]
    assert s.servo6_raw == 1900 and s.servo14_raw == 2000 and s.servo13_raw == 0
    assert h.command(m.MAV_CMD_DO_REPEAT_SERVO, 7, 1100, 2, 1.0).result == m.MAV_RESULT_ACCEPTED
    seen = [(h.v.time_s, h.c.servo_pwm()[6])]
    for _ in range(300):
        h.run(0.01)
        seen.append((h.v.time_s, h.c.servo_pwm()[6]))
    flips = [(t, v) for (t, v), (_t0, v0) in zip(seen[1:], seen) if v != v0]
    assert seen[0][1] == 1100 and [v for _t, v in flips] == [1500, 1100, 1500]  # 2 cycles, ends at trim
    gaps = [b[0] - a[0] for a, b in zip(flips, flips[1:])]
    assert gaps == pytest.approx([0.5, 0.5], abs=0.011)  # half the 1 s cycle
    assert h.command(m.MAV_CMD_DO_REPEAT_SERVO, 7, 1100, 2, 0).result == m.MAV_RESULT_DENIED
