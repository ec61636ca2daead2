"""The 747 vehicle in one process over the in-memory MAVLink link, in simulated time: it starts
flying, holds and changes heading under each lateral law, circles, returns home, flies a
mission, and refuses what it cannot do with a reason while it keeps flying."""

from __future__ import annotations

import math

import pytest
from support import Harness, m
from test_mavlink_services import item, upload

from autopilot.frames import geodetic_to_ne, ned_to_geodetic, wrap_pi

MANUAL, FBWA, CRUISE, AUTO, RTL, LOITER, GUIDED = 0, 5, 7, 10, 11, 12, 15


def b747(**params) -> Harness:
    h = Harness(plant="b747", seed=3, extra_params=params)
    h.run(1.0)
    return h


def heading_deg(h) -> float:
    return math.degrees(h.v.x[4]) % 360.0


def test_starts_armed_in_cruise_at_the_flight_condition_and_reports_it():
    h = b747()
    h.run(3.0)
    hb = h.gcs.of_type("HEARTBEAT")[-1]
    assert hb.type == m.MAV_TYPE_FIXED_WING and hb.custom_mode == CRUISE
    assert hb.base_mode & m.MAV_MODE_FLAG_SAFETY_ARMED
    hud = h.gcs.of_type("VFR_HUD")[-1]
    assert hud.airspeed == pytest.approx(85.75, abs=0.05)
    assert hud.groundspeed == pytest.approx(85.75, abs=0.5)
    assert hud.heading in (359, 0)
    assert hud.alt == pytest.approx(11000.0, abs=1.0)
    assert h.gcs.of_type("EXTENDED_SYS_STATE")[-1].landed_state == m.MAV_LANDED_STATE_IN_AIR


def test_arm_is_acknowledged_and_disarm_takeoff_speed_are_refused_with_reasons():
    h = b747()
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == m.MAV_RESULT_ACCEPTED
    for force in (0, 21196):
        ack = h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 0, force)
        assert ack.result == m.MAV_RESULT_FAILED
        assert any("airborne" in t for t in h.statustexts())
    assert h.c.armed
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 100).result == m.MAV_RESULT_UNSUPPORTED
    assert h.command(m.MAV_CMD_NAV_LAND).result == m.MAV_RESULT_UNSUPPORTED
    ack = h.command(m.MAV_CMD_DO_CHANGE_SPEED, 0, 100.0, -1)
    assert ack.result == m.MAV_RESULT_DENIED and any("85.75" in t for t in h.statustexts())
    ack = h.command(m.MAV_CMD_CONDITION_YAW, float("nan"), 0, 1, 0)
    assert ack.result == m.MAV_RESULT_DENIED
    h.run(5.0)
    assert abs(h.v.x[3]) < 0.01 and h.c.mode.number == CRUISE  # still flying level


@pytest.mark.parametrize(
    "ctrl,observer,settle_s", [(0, 0, 90.0), (1, 1, 120.0), (2, 0, 120.0)], ids=["pid", "lqr-observer", "pp-full-state"]
)
def test_cruise_turns_to_a_commanded_heading_and_holds_it(ctrl, observer, settle_s):
    """A 90 deg heading change by MAV_CMD_CONDITION_YAW in CRUISE. The PP and LQR loops are the
    seed's slow regulators (spiral poles -0.0346 and -0.078) flown on the turn-entry reference
    model; their heading loop is still slower than the cascade's (B7_HDG_GAIN_SF < B7_HDG_GAIN)."""
    h = b747(CTRL_TYPE=ctrl, B7_OBSERVER=observer)
    assert h.command(m.MAV_CMD_CONDITION_YAW, 90.0, 0, 1, 0).result == m.MAV_RESULT_ACCEPTED
    peak_bank, peak_hdg = [0.0], [0.0]

    def track():
        peak_bank[0] = max(peak_bank[0], abs(h.v.x[3]))
        peak_hdg[0] = max(peak_hdg[0], wrap_pi(h.v.x[4]))
        return False

    h.until(track, settle_s)
    assert abs(wrap_pi(h.v.x[4] - math.radians(90.0))) < math.radians(3.0), heading_deg(h)
    # overshoot: 0.0 / 0.6 / 0.5 deg measured (seed 3, docs/b747.md); 6.8 deg for LQR without
    # the turn-entry reference model
    assert peak_hdg[0] < math.radians(92.0), math.degrees(peak_hdg[0])
    assert peak_bank[0] <= math.radians(h.v.params["ROLL_LIMIT_DEG"]) * 1.05
    assert peak_bank[0] > math.radians(10.0)  # it banked to turn
    assert abs(h.v.x[0]) < 0.5  # small sideslip
    law = h.gcs.of_type("NAMED_VALUE_INT")[-1]
    assert law.name == "CTRL_LAW" and law.value == ctrl


def test_law_switch_in_flight_by_param_set_keeps_flying():
    h = b747()
    h.command(m.MAV_CMD_CONDITION_YAW, 45.0, 0, 1, 0)
    h.run(20.0)
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"CTRL_TYPE", 2, m.MAV_PARAM_TYPE_REAL32))
    h.run(20.0)
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"CTRL_TYPE", 0, m.MAV_PARAM_TYPE_REAL32))
    h.run(100.0)
    assert h.c.law == "pid"
    assert abs(wrap_pi(h.v.x[4] - math.radians(45.0))) < math.radians(3.0)
    texts = h.statustexts()
    assert "Lateral law: pp" in texts and "Lateral law: pid" in texts


def test_fbwa_banks_to_the_stick_times_the_roll_limit():
    h = b747(CTRL_TYPE=0)
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, FBWA).result == 0
    for _ in range(40):  # half right stick for 40 s
        h.gcs.send(m.MAVLink_rc_channels_override_message(1, 1, 1750, 1500, 1500, 1500, 0, 0, 0, 0))
        h.run(1.0)
    assert math.degrees(h.v.x[3]) == pytest.approx(0.5 * h.v.params["ROLL_LIMIT_DEG"], abs=1.5)


def test_gps_loss_refuses_position_modes_and_cruise_keeps_flying():
    h = b747()
    h.v.params.set("SIM_GPS_DISABLE", 1)
    h.run(6.0)
    assert not h.c.est.position_ok
    ack = h.command(m.MAV_CMD_DO_SET_MODE, 1, LOITER)
    assert ack.result == m.MAV_RESULT_FAILED and any("requires position" in t for t in h.statustexts())
    h.run(30.0)
    assert h.c.mode.number == CRUISE and abs(h.v.x[4]) < math.radians(2.0)
    h.v.params.set("SIM_GPS_DISABLE", 0)
    h.run(2.0)
    assert h.c.est.position_ok


def test_manual_without_rc_is_refused_in_the_air():
    h = b747()
    ack = h.command(m.MAV_CMD_DO_SET_MODE, 1, MANUAL)
    assert ack.result == m.MAV_RESULT_FAILED and h.c.mode.number == CRUISE
    assert any("requires RC" in t for t in h.statustexts())


def test_loiter_circles_at_the_loiter_radius():
    h = b747(CTRL_TYPE=0)
    h.run(5.0)
    centre = (h.v.x[5], h.v.x[6])
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, LOITER).result == 0
    h.run(300.0)
    dists = []
    h.until(lambda: dists.append(math.hypot(h.v.x[5] - centre[0], h.v.x[6] - centre[1])) and False, 150.0)
    R = h.v.params["WP_LOITER_RAD"]
    assert min(dists) > 0.85 * R and max(dists) < 1.15 * R, (min(dists), max(dists))


def test_reposition_at_another_altitude_is_refused_and_at_cruise_altitude_it_goes_there():
    """DO_REPOSITION switches to GUIDED first (the command service does, as ArduPlane); the
    refused target leaves it circling where it was."""
    h = b747(CTRL_TYPE=0)
    lat, lon, _ = ned_to_geodetic(h.v.home[0], h.v.home[1], 0.0, 0.0, 15000.0, 0.0)
    ack = h.command(m.MAV_CMD_DO_REPOSITION, -1, 1, 0, 0, lat, lon, 500.0)
    assert ack.result == m.MAV_RESULT_DENIED
    assert any("Guided refused: alt 11500 m, held 11000" in t for t in h.statustexts())
    assert h.c.guided_target == pytest.approx((h.v.x[5], h.v.x[6]), abs=2000.0)  # no new target taken
    ack = h.command(m.MAV_CMD_DO_REPOSITION, -1, 1, 0, 0, lat, lon, 0.0)  # relative 0 = cruise altitude
    assert ack.result == m.MAV_RESULT_ACCEPTED and h.c.mode.number == GUIDED
    h.run(300.0)
    d = math.hypot(h.v.x[5] - 0.0, h.v.x[6] - 15000.0)
    assert d < 1.2 * h.v.params["WP_LOITER_RAD"]


def test_position_targets_outside_guided_or_at_another_altitude_are_refused():
    h = b747()
    lat, lon, _ = ned_to_geodetic(h.v.home[0], h.v.home[1], 0.0, 3000.0, 3000.0, 0.0)

    def target(alt):
        h.gcs.clear()
        h.send_global_target(lat, lon, alt)
        h.run(1.2)
        return h.statustexts()

    assert any("not in GUIDED" in t for t in target(0.0))
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, GUIDED).result == 0
    assert any("Guided refused: alt 11200 m, held 11000" in t for t in target(200.0))
    assert any("not finite" in t for t in target(float("nan")))
    before = h.c.guided_target
    target(0.0)
    n, e = geodetic_to_ne(h.v.home[0], h.v.home[1], lat, lon)
    assert h.c.guided_target == pytest.approx((n, e), abs=1.0) and h.c.guided_target != before


def test_rtl_flies_home_and_circles_it():
    h = b747(CTRL_TYPE=0)
    h.command(m.MAV_CMD_CONDITION_YAW, 90.0, 0, 1, 0)
    h.run(120.0)  # some 9 km out
    assert math.hypot(h.v.x[5], h.v.x[6]) > 7000.0
    assert h.command(m.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == 0 and h.c.mode.number == RTL
    h.run(280.0)
    assert math.hypot(h.v.x[5], h.v.x[6]) < 1.2 * h.v.params["WP_LOITER_RAD"]


def test_mission_items_at_another_altitude_or_needing_a_runway_are_refused():
    h = b747()
    home = h.v.home
    lat, lon, _ = ned_to_geodetic(home[0], home[1], 0.0, 5000.0, 0.0, 0.0)
    base = item(0, 16, home[0], home[1], 11000.0, frame=m.MAV_FRAME_GLOBAL_INT)
    ack = upload(h, [base, item(1, 16, lat, lon, 300.0)])
    assert ack.type == m.MAV_MISSION_INVALID_PARAM7
    assert any("item 1: alt 11300 m, held 11000" in t for t in h.statustexts())
    ack = upload(h, [base, item(1, 22, 0, 0, 0.0)])  # NAV_TAKEOFF
    assert ack.type == m.MAV_MISSION_UNSUPPORTED
    ack = upload(h, [base, item(1, 16, lat, lon, 11000.0, frame=m.MAV_FRAME_GLOBAL_INT)])
    assert ack.type == m.MAV_MISSION_ACCEPTED  # absolute 11000 m is the cruise altitude
    assert h.c.mode.number == CRUISE and h.c.armed


def test_auto_flies_to_a_waypoint_then_loiters_at_the_next_item():
    h = b747(CTRL_TYPE=0)
    home = h.v.home
    wp = ned_to_geodetic(home[0], home[1], 0.0, 5000.0, 0.0, 0.0)
    lo = ned_to_geodetic(home[0], home[1], 0.0, 5000.0, 8000.0, 0.0)
    items = [
        item(0, 16, home[0], home[1], 11000.0, frame=m.MAV_FRAME_GLOBAL_INT),
        item(1, 16, wp[0], wp[1], 0.0),
        item(2, 17, lo[0], lo[1], 0.0),
    ]
    assert upload(h, items).type == m.MAV_MISSION_ACCEPTED
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, AUTO).result == 0
    h.gcs.clear()
    closest = [1e9]
    h.until(lambda: closest.__setitem__(0, min(closest[0], math.hypot(h.v.x[5] - 5000.0, h.v.x[6]))) and False, 400.0)
    assert [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")] == [1]
    assert closest[0] < h.v.params["WP_RADIUS"]
    n, e = geodetic_to_ne(home[0], home[1], lo[0], lo[1])
    d = math.hypot(h.v.x[5] - n, h.v.x[6] - e)
    assert abs(d - h.v.params["WP_LOITER_RAD"]) < 0.2 * h.v.params["WP_LOITER_RAD"]
    assert h.c.mode.number == AUTO and h.gcs.of_type("MISSION_CURRENT")[-1].seq == 2
