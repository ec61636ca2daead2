"""Mission commands, fence and rally on the vehicles other than the quadcopter, in simulated
time: the 747's ArduPlane subset (LOITER_TURNS radius/count/direction, LOITER_TIME, DO_JUMP,
LOITER_TO_ALT at the held altitude, the refusals with their reasons), the fence breach and its
action on the 747 (ArduPlane's RTL / GUIDED), DORA (RTL to the rally point) and the airship
(LAND), DO_SET_SERVO outputs in SERVO_OUTPUT_RAW, and the capability bits on every vehicle."""

from __future__ import annotations

import math

import pytest
from support import Harness, joined_statustexts, m
from test_fence_rally import rally_item, upload_typed
from test_mavlink_services import upload

from autopilot import geofence as gf
from autopilot import mission_commands as mc
from autopilot.frames import geodetic_to_ne, ned_to_geodetic, wrap_pi
from autopilot.vehicles.airship import modes as am
from autopilot.vehicles.dora import stack as ds

AUTO, RTL, GUIDED = 10, 11, 15  # ArduPlane numbers


def b747(**params) -> Harness:
    h = Harness(plant="b747", seed=3, extra_params=params)
    h.run(1.0)
    return h


def at(h, n, e):
    """lat, lon of the point n, e metres from the vehicle's origin."""
    o = h.c.origin
    lat, lon, _ = ned_to_geodetic(o[0], o[1], 0, n, e, 0)
    return lat, lon


def row(h, seq, cmd, n=None, e=None, p=(0, 0, 0, 0), alt=0.0):
    lat, lon = at(h, n, e) if n is not None else (0.0, 0.0)
    ps = list(p) + [0] * (4 - len(p))
    return m.MAVLink_mission_item_int_message(
        1,
        1,
        seq,
        m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        cmd,
        0,
        1,
        *ps,
        int(round(lat * 1e7)),
        int(round(lon * 1e7)),
        alt,
        0,
    )


def plan(h, *rows):
    """Upload home + rows of (cmd, n, e, params...); returns the MISSION_ACK."""
    items = [row(h, 0, 16, 0, 0)]
    for k, (cmd, n, e, *p) in enumerate(rows, start=1):
        items.append(row(h, k, cmd, n, e, p))
    return upload(h, items)


def pos_ne(h):
    return h.c.nav.pos_ne_m


def reached(h):
    return [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")]


def test_b747_loiter_turns_radius_count_and_direction():
    """Under the PID cascade: the seed's LQR is a slow regulator and swings +-700 m about a
    2500 m circle (README, 747 missions)."""
    h = b747(CTRL_TYPE=0)
    centre = (9000.0, 0.0)
    assert plan(h, (mc.NAV_LOITER_TURNS, *centre, 1, 0, -2500, 0), (mc.NAV_WAYPOINT, 20000, 0)).type == 0
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, AUTO).result == 0
    assert h.until(lambda: h.c.auto.commands.on_circle, 200)
    track = []
    assert h.until(lambda: track.append(pos_ne(h)) or 1 in reached(h), 600)
    radii = [math.hypot(p[0] - centre[0], p[1] - centre[1]) for p in track]
    assert sum(radii) / len(radii) == pytest.approx(2500.0, rel=0.03)  # 2502 m measured
    assert max(abs(r - 2500.0) for r in radii[len(radii) // 2 :]) < 50.0  # settled on the circle
    bearings = [math.atan2(p[1] - centre[1], p[0] - centre[0]) for p in track]
    turned = sum(wrap_pi(b - a) for a, b in zip(bearings, bearings[1:]))
    assert turned == pytest.approx(-2 * math.pi, abs=0.15)  # one turn, counter-clockwise
    assert h.c.mode.number == AUTO and h.c.mission_current == 2


def test_b747_loiter_time_do_jump_and_loiter_to_alt():
    h = b747()
    rows = [
        (mc.NAV_WAYPOINT, 2000, 0),
        (mc.NAV_LOITER_TIME, 6000, 0, 40),
        (mc.DO_JUMP, 0, 0, 2, 1),
        (mc.NAV_LOITER_TO_ALT, 6000, 0),
        (mc.NAV_RETURN_TO_LAUNCH, None, None),
    ]
    assert plan(h, *rows).type == 0
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, AUTO).result == 0
    times = {}

    def watch():
        for r in h.gcs.of_type("MISSION_ITEM_REACHED"):
            times.setdefault(len(times), (r.seq, h.v.time_s))
        h.gcs.clear()
        return h.c.mode.number == RTL

    start_on = []
    assert h.until(
        lambda: (not start_on and h.c.auto.commands.on_circle and start_on.append(h.v.time_s)) or watch(), 400
    )
    seqs = [s for s, _t in times.values()]
    assert seqs == [1, 2, 2, 4, 5]  # the loiter flown twice by DO_JUMP, then LOITER_TO_ALT, RTL
    t = [tt for _s, tt in times.values()]
    assert t[2] - t[1] == pytest.approx(40.0, abs=0.2)  # the second loiter starts on the circle
    assert t[1] - start_on[0] == pytest.approx(40.0, abs=0.2)  # counted from reaching the circle
    assert t[3] - t[2] < 0.5  # LOITER_TO_ALT: altitude held, on the circle already
    assert "Mission complete, changing mode to RTL" not in h.statustexts()  # ended by the RTL item


@pytest.mark.parametrize(
    "cmd,p,alt,result,words",
    [
        (mc.NAV_LAND, (), 0.0, m.MAV_MISSION_UNSUPPORTED, "MAV_CMD_NAV_LAND (21): the 747 model is a cruise model"),
        (mc.NAV_TAKEOFF, (), 0.0, m.MAV_MISSION_UNSUPPORTED, "cannot take off"),
        (mc.CONDITION_DELAY, (5,), 0.0, m.MAV_MISSION_UNSUPPORTED, "MAV_CMD_CONDITION_DELAY (112)"),
        (mc.DO_CHANGE_SPEED, (0, 100), 0.0, m.MAV_MISSION_INVALID_PARAM2, "holds 85.75 m/s"),
        (mc.NAV_LOITER_TURNS, (1, 0, 800), 0.0, m.MAV_MISSION_INVALID_PARAM3, "below the 747's"),
        (mc.NAV_LOITER_TO_ALT, (), 500.0, m.MAV_MISSION_INVALID_PARAM7, "holds its altitude"),
    ],
)
def test_b747_refuses_what_its_model_cannot_fly_with_the_reason(cmd, p, alt, result, words):
    h = b747()
    items = [row(h, 0, 16, 0, 0), row(h, 1, mc.NAV_WAYPOINT, 3000, 0), row(h, 2, cmd, 5000, 0, p, alt=alt)]
    assert upload(h, items).type == result
    assert any(words in t for t in joined_statustexts(h.gcs.of_type("STATUSTEXT"))), h.statustexts()


def test_b747_accepts_its_speed_and_the_land_start_marker():
    h = b747()
    rows = [(mc.DO_CHANGE_SPEED, None, None, 0, 85.75), (mc.DO_LAND_START, 3000, 0), (mc.NAV_WAYPOINT, 3000, 0)]
    assert plan(h, *rows).type == 0
    # the command that would fly the landing sequence is refused with the reason
    assert h.command(m.MAV_CMD_DO_LAND_START).result == m.MAV_RESULT_UNSUPPORTED
    assert any("cannot land" in t for t in h.statustexts())


@pytest.mark.parametrize("action,mode", [(gf.PLANE_RTL, RTL), (gf.PLANE_GUIDED, GUIDED)])
def test_b747_fence_breach_takes_arduplanes_action(action, mode):
    h = b747(FENCE_TYPE=gf.CIRCLE, FENCE_RADIUS=3000, FENCE_ACTION=action)
    rally_ne = (2000.0, 1500.0)  # 1.8 km from the breach, inside RALLY_LIMIT_KM
    lat, lon = at(h, *rally_ne)
    rally = m.MAVLink_mission_item_int_message(
        1, 1, 0, m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 5100, 0, 1, 0, 0, 0, 0, int(lat * 1e7), int(lon * 1e7), 0, 2
    )
    assert upload_typed(h, [rally], 2).type == 0
    assert h.command(m.MAV_CMD_DO_FENCE_ENABLE, 1).result == m.MAV_RESULT_ACCEPTED
    crossed = []
    assert h.until(
        lambda: (math.hypot(*pos_ne(h)) > 3000 and crossed.append(h.v.time_s)) or h.c.mode.number == mode, 80
    )
    assert crossed and h.c.geofencing.last_breach_us * 1e-6 - crossed[0] <= 0.05  # the 25 Hz check
    assert "Circle fence breached" in h.statustexts()
    st = h.gcs.of_type("FENCE_STATUS")[-1]
    assert st.breach_status == 1 and st.breach_type == m.FENCE_BREACH_BOUNDARY
    if mode == RTL:  # RTL to the rally point (ArduPlane: RALLY_INCL_HOME 0, home only beyond the limit)
        assert h.c.rtl_centre == pytest.approx(rally_ne, abs=1.0)
    else:  # GUIDED to the fence return point; none uploaded, so home
        assert h.c.guided_target == pytest.approx((0.0, 0.0), abs=1.0)


def test_b747_fence_report_only_keeps_flying_the_mode():
    h = b747(FENCE_TYPE=gf.CIRCLE, FENCE_RADIUS=1000, FENCE_ACTION=0, FENCE_ENABLE=1)
    assert h.until(lambda: h.c.geofencing.fence.breaches, 30)
    h.run(2.0)
    assert h.c.mode.number == 7  # still CRUISE


def dora_airborne(h, alt=10.0):
    h.wait_position()
    assert h.c.set_mode(ds.LOITER)[0] == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, alt).result == 0
    assert h.until(lambda: abs(h.v.x[6] - alt) < 0.5, 60)


def test_dora_breaches_its_fence_and_returns_to_the_rally_point():
    h = Harness(plant="dora", seed=5, extra_params={"FENCE_TYPE": gf.CIRCLE, "FENCE_RADIUS": 30})
    dora_airborne(h)
    # 14 m from where it breaches, home 30 m: the rally point is nearer (RALLY_INCL_HOME 1)
    assert upload_typed(h, [rally_item(h, 0, 20, 10, 10)], 2).type == 0
    assert h.command(m.MAV_CMD_DO_FENCE_ENABLE, 1).result == m.MAV_RESULT_ACCEPTED
    hn = h.c.home_ned()
    assert h.c.guided_position(hn[0] + 60.0, hn[1], hn[2] - 10.0)[0] == 0
    assert h.until(lambda: h.c.mode.number == ds.RTL, 120)
    assert "Circle fence breached" in h.statustexts()
    assert h.until(lambda: not h.c.armed, 400)
    lat0, lon0, _ = h.c.home
    lat, lon, _ = h.c.position_geodetic()
    n, e = geodetic_to_ne(lat0, lon0, lat, lon)
    assert math.hypot(n - 20.0, e - 10.0) < 6.0  # landed at the rally point (DORA lands within 6 m),
    assert math.hypot(n, e) > 15.0  # not at home


def test_airship_breach_lands_it_as_it_has_no_rtl():
    h = Harness(seed=7, plant="airship", extra_params={"FENCE_TYPE": gf.CIRCLE, "FENCE_RADIUS": 150})
    h.wait_position()
    assert h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, am.LOITER).result == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10).result == 0
    assert h.command(m.MAV_CMD_DO_FENCE_ENABLE, 1).result == m.MAV_RESULT_ACCEPTED
    assert h.until(lambda: h.c.mode.number == am.LAND, 120)  # LOITER flies the track out of the circle
    assert h.c.geofencing.last_response == ("RTL", "LAND")
    assert "Circle fence breached" in h.statustexts()


@pytest.mark.parametrize("plant,channel", [("dora", 4), ("b747", 5)])
def test_mission_servo_output_follows_the_vehicles_own_outputs(plant, channel):
    h = Harness(plant=plant, seed=2)
    h.wait_position() if plant == "dora" else h.run(1.0)
    own = len(h.c.outputs)
    ack = h.command(m.MAV_CMD_DO_SET_SERVO, 1, 1900)
    assert ack.result == m.MAV_RESULT_FAILED  # its own actuator
    assert h.command(m.MAV_CMD_DO_SET_SERVO, channel, 1800).result == m.MAV_RESULT_ACCEPTED
    assert h.command(m.MAV_CMD_DO_SET_RELAY, 0, 1).result == m.MAV_RESULT_ACCEPTED
    h.run(1.0)
    s = h.gcs.of_type("SERVO_OUTPUT_RAW")[-1]
    assert getattr(s, f"servo{channel}_raw") == 1800 and s.servo13_raw == 2000
    assert all(1000 <= getattr(s, f"servo{k}_raw") <= 2000 for k in range(1, own + 1))
    assert h.command(m.MAV_CMD_DO_REPEAT_SERVO, channel, 1100, 1, 1.0).result == m.MAV_RESULT_ACCEPTED
    seen = set()
    for _ in range(60):
        h.run(0.02)
        seen.add(h.c.servo_pwm()[channel - 1])
    assert seen == {1100, 1500}  # one cycle: the PWM, then trim (the repeat runs on this vehicle)


def test_b747_mission_servo_item_is_output_in_auto():
    h = b747()
    assert plan(h, (mc.DO_SET_SERVO, None, None, 6, 1234), (mc.NAV_WAYPOINT, 5000, 0)).type == 0
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, AUTO).result == 0
    h.run(1.0)
    assert h.gcs.of_type("SERVO_OUTPUT_RAW")[-1].servo6_raw == 1234


@pytest.mark.parametrize("plant", ["quadcopter", "airship", "dora", "b747"])
def test_every_vehicle_claims_fence_and_rally(plant):
    h = Harness(plant=plant, seed=1)
    h.run(1.0)
    h.command(m.MAV_CMD_REQUEST_MESSAGE, m.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    caps = h.gcs.of_type("AUTOPILOT_VERSION")[-1].capabilities
    assert caps & m.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE and caps & m.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY


def test_b747_loiter_example_mission_flies_to_its_rtl():
    import os

    from test_mission_commands import wpl_items

    path = os.path.join(
        os.path.dirname(os.path.dirname(os.path.dirname(__file__))), "missions", "b747_loiters_jump.waypoints"
    )
    h = b747(CTRL_TYPE=0)
    assert upload(h, wpl_items(path)).type == 0
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, AUTO).result == 0
    seqs = []

    def watch():
        seqs.extend(r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED"))
        h.gcs.clear()
        return h.c.mode.number == RTL

    assert h.until(watch, 900)
    assert seqs == [2, 3, 5, 5, 7, 8]
    assert h.c.servo_pwm()[5] == 1700
