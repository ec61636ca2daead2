"""Pure helpers: vehicle clock, ramp profile, status line, mission item conversion."""

import os

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402

from gcs_tools.connect import VehicleClock, command_name, enum_name  # noqa: E402
from gcs_tools.errors import GcsError  # noqa: E402
from gcs_tools.fly import resolve_takeoff_alt  # noqa: E402
from gcs_tools.mission import item_from_message, item_int_fields  # noqa: E402
from gcs_tools.monitor import status_line  # noqa: E402
from gcs_tools.ramp import TYPE_MASK, Ramp, ramp_takeoff_alt  # noqa: E402
from gcs_tools.waypoints import MissionItem  # noqa: E402


def test_vehicle_clock_estimates_speedup_and_caps_extrapolation():
    clock = VehicleClock(max_extrapolation_s=0.3)
    assert clock.now(wall=0.0) is None
    for i in range(11):  # 10x: 1 vehicle second per 0.1 wall second
        clock.update(1000 * i, wall=0.1 * i)
    assert clock.speedup() == pytest.approx(10.0)
    assert clock.now(wall=1.0) == pytest.approx(10.0)
    assert clock.now(wall=1.02) == pytest.approx(10.2)
    assert clock.now(wall=5.0) == pytest.approx(10.3)  # paused vehicle: capped
    clock.update(9500, wall=1.1)  # older stamp ignored
    assert clock.last_sample_s == 10.0
    clock.update(200, wall=1.2)  # reboot resets
    assert clock.last_sample_s == 0.2


def test_ramp_profile_up_and_down():
    up = Ramp(start_alt=3.0, to_alt=13.0, rate=2.0, t0=100.0)
    assert up.duration == 5.0
    assert [up.target(t) for t in (99.0, 100.0, 101.5, 105.0, 200.0)] == [3.0, 3.0, 6.0, 13.0, 13.0]
    assert (up.climb_rate(102.0), up.climb_rate(105.0)) == (2.0, 0.0)
    down = Ramp(start_alt=10.0, to_alt=4.0, rate=1.0, t0=0.0)
    assert down.target(2.0) == 8.0 and down.climb_rate(2.0) == -1.0
    assert TYPE_MASK == 0b110111011000  # x, y, z and vz used


def test_ramp_takeoff_altitude():
    assert ramp_takeoff_alt(30.0) == 3.0
    assert ramp_takeoff_alt(2.0) == 2.0
    with pytest.raises(GcsError, match="below 1 m"):
        ramp_takeoff_alt(0.5)


def test_resolve_takeoff_alt():
    home = MissionItem(0, 16, 0, lat_deg=1, lon_deg=2, alt_m=100)
    wp = MissionItem(1, 16, 3, alt_m=30)
    takeoff = MissionItem(2, 22, 3, alt_m=25)
    assert resolve_takeoff_alt([home, wp, takeoff], None) == 25.0
    assert resolve_takeoff_alt([home, wp], None) == 10.0
    assert resolve_takeoff_alt([home, wp, takeoff], 7.5) == 7.5
    with pytest.raises(ValueError):
        resolve_takeoff_alt([home, wp], -1.0)


def test_item_int_conversion_round_trip():
    item = MissionItem(3, 16, 3, 1.5, 0, 0, 45.0, -35.3614621, 149.1654379, 20.5, 0, 1)
    fields = item_int_fields(item)
    assert (fields["frame"], fields["x"], fields["y"], fields["z"]) == (6, -353614621, 1491654379, 20.5)
    msg = mavlink2.MAVLink_mission_item_int_message(1, 1, **fields)
    assert item_from_message(msg) == item


def test_names():
    assert enum_name("MAV_RESULT", 4) == "MAV_RESULT_FAILED"
    assert enum_name("MAV_RESULT", 250) == "MAV_RESULT(250)"
    assert command_name(22) == "NAV_TAKEOFF"


def test_status_line_with_missing_and_present_data():
    assert status_line({}) == "- - alt - gs - hdg - gps - batt - wp -"
    hb = mavlink2.MAVLink_heartbeat_message(2, 3, 1 | 128, 4, 4, 3)
    gpi = mavlink2.MAVLink_global_position_int_message(0, 0, 0, 0, -40, 300, 400, 0, 27000)
    line = status_line({"HEARTBEAT": hb, "GLOBAL_POSITION_INT": gpi})
    assert line == "GUIDED ARMED alt 0.0m gs 5.0m/s hdg 270 gps - batt - wp -"


def test_mode_numbers_follow_the_heartbeat_type():
    from pymavlink.dialects.v20 import ardupilotmega as mav2

    from gcs_tools.connect import mode_numbers

    assert mode_numbers(mav2.MAV_TYPE_QUADROTOR)["GUIDED"] == 4
    assert mode_numbers(mav2.MAV_TYPE_FIXED_WING)["AUTO"] == 10
    assert mode_numbers(mav2.MAV_TYPE_FIXED_WING)["CRUISE"] == 7
    blimp = mode_numbers(mav2.MAV_TYPE_AIRSHIP)
    assert blimp["LOITER"] == 3 and blimp["AUTO"] == 5 and "GUIDED" not in blimp
    assert mode_numbers(None)["AUTO"] == 3  # no heartbeat yet: copter names


def test_a_blimp_link_uses_loiter_as_its_guided_mode_and_refuses_unknown_names():
    from pymavlink.dialects.v20 import ardupilotmega as mav2

    from gcs_tools.connect import VehicleLink
    from gcs_tools.errors import GcsError

    link = VehicleLink.__new__(VehicleLink)  # no socket: only the heartbeat matters here
    link.heartbeat = mav2.MAVLink_heartbeat_message(mav2.MAV_TYPE_AIRSHIP, 3, 0, 3, 3, 3)
    assert not link.is_copter
    assert link.guided_mode == "LOITER"
    assert link.mode_number("AUTO") == 5
    with pytest.raises(GcsError, match="no GUIDED mode"):
        link.mode_number("GUIDED")
