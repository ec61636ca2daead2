"""The mission command table: numbers pinned to pymavlink, kinds, per-command checks and the
refusals that name the command and the reason."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import ardupilotmega as m

from autopilot import mission as mi
from autopilot import mission_commands as mc


def item(cmd, *p, lat=-35.36, lon=149.16, alt=10.0, frame=mi.FRAME_GLOBAL_RELATIVE_ALT_INT, seq=3):
    ps = list(p) + [0.0] * (4 - len(p))
    return mi.MissionItem(seq, cmd, frame, *ps, lat_deg=lat, lon_deg=lon, alt_m=alt)


def test_numbers_and_names_are_pymavlinks():
    for number, name in mc.NAMES.items():
        assert getattr(m, name) == number, name
    assert mc.command_name(82) == "MAV_CMD_NAV_SPLINE_WAYPOINT (82)"


def test_kinds_follow_ap_mission():
    assert mc.kind(mc.NAV_SPLINE_WAYPOINT) == mc.NAV
    assert mc.kind(mc.NAV_DELAY) == mc.NAV
    assert mc.kind(mc.CONDITION_YAW) == mc.CONDITION
    assert mc.kind(mc.DO_SET_SERVO) == mc.DO and mc.kind(mc.IMAGE_START_CAPTURE) == mc.DO


def test_every_copter_command_validates_with_sensible_params():
    good = {
        mc.NAV_LOITER_TURNS: (2, 0, 10),
        mc.CONDITION_YAW: (90, 20, 1, 0),
        mc.DO_SET_SERVO: (6, 1900),
        mc.DO_REPEAT_SERVO: (6, 1900, 3, 2),
        mc.DO_SET_RELAY: (0, 1),
        mc.DO_REPEAT_RELAY: (1, 2, 1),
        mc.DO_JUMP: (1, 2),
        mc.DO_CHANGE_SPEED: (0, 3),
        mc.NAV_DELAY: (5,),
        mc.DO_FENCE_ENABLE: (1,),
    }
    for cmd in mc.COPTER.supported:
        mc.COPTER.validate(item(cmd, *good.get(cmd, ())))


def test_unsupported_commands_are_refused_naming_command_and_reason():
    with pytest.raises(mi.MissionItemError) as e:
        mc.COPTER.validate(item(mc.NAV_PAYLOAD_PLACE))
    assert e.value.result == mi.MISSION_UNSUPPORTED
    assert "MAV_CMD_NAV_PAYLOAD_PLACE (94)" in str(e.value) and "gripper" in str(e.value)
    with pytest.raises(mi.MissionItemError) as e:
        mc.COPTER.validate(item(31000))
    assert "command 31000" in str(e.value) and e.value.command == 31000


@pytest.mark.parametrize(
    "cmd,params,result,words",
    [
        (mc.NAV_LOITER_TURNS, (0, 0, 10), mi.MISSION_INVALID_PARAM1, "turns"),
        (mc.CONDITION_YAW, (90, 20, 2, 0), mi.MISSION_INVALID_PARAM3, "direction"),
        (mc.CONDITION_YAW, (90, -1, 1, 0), mi.MISSION_INVALID_PARAM2, "rate"),
        (mc.DO_SET_SERVO, (17, 1500), mi.MISSION_INVALID_PARAM1, "servo 17"),
        (mc.DO_SET_SERVO, (5, 1500.5), mi.MISSION_INVALID_PARAM2, "PWM"),
        (mc.DO_REPEAT_SERVO, (5, 1500, 2, 0), mi.MISSION_INVALID_PARAM4, "cycle"),
        (mc.DO_SET_RELAY, (0, 3), mi.MISSION_INVALID_PARAM2, "setting"),
        (mc.DO_JUMP, (2, -2), mi.MISSION_INVALID_PARAM2, "repeat"),
        (mc.NAV_DELAY, (-1, 25, 0, 0), mi.MISSION_INVALID_PARAM2, "hour"),
        (mc.NAV_WAYPOINT, (-1,), mi.MISSION_INVALID_PARAM1, "hold"),
        (mc.DO_FENCE_ENABLE, (3,), mi.MISSION_INVALID_PARAM1, "param1"),
    ],
)
def test_bad_parameters_name_the_parameter(cmd, params, result, words):
    with pytest.raises(mi.MissionItemError) as e:
        mc.COPTER.validate(item(cmd, *params))
    assert e.value.result == result and words in str(e.value)


def test_position_checks_and_nan_yaw():
    with pytest.raises(mi.MissionItemError) as e:
        mc.COPTER.validate(item(mc.NAV_SPLINE_WAYPOINT, lat=91.0))
    assert e.value.result == mi.MISSION_INVALID_PARAM5_X
    with pytest.raises(mi.MissionItemError) as e:
        mc.COPTER.validate(item(mc.NAV_WAYPOINT, frame=10))
    assert e.value.result == mi.MISSION_UNSUPPORTED_FRAME
    mc.COPTER.validate(item(mc.NAV_WAYPOINT, 0, 0, 0, math.nan))
    with pytest.raises(mi.MissionItemError):
        mc.COPTER.validate(item(mc.NAV_WAYPOINT, math.inf))


def test_describe_lists_every_supported_command():
    rows = mc.COPTER.describe()
    assert len(rows) == len(mc.COPTER.supported)
    assert ("NAV_SPLINE_WAYPOINT", mc.COPTER.supported[82]) in rows
