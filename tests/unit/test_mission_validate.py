"""validate_item: each refusal answers with the MAV_MISSION_RESULT that names the bad field."""

from __future__ import annotations

import math

import pytest

from autopilot import mission as ms
from autopilot.mission import MissionItem, MissionItemError, validate_item


def _wp(**kw) -> MissionItem:
    base = dict(
        seq=1,
        command=ms.NAV_WAYPOINT,
        frame=ms.FRAME_GLOBAL_RELATIVE_ALT_INT,
        lat_deg=47.3977,
        lon_deg=8.5456,
        alt_m=20.0,
    )
    base.update(kw)
    return MissionItem(**base)


def _result(item: MissionItem) -> int:
    with pytest.raises(MissionItemError) as ei:
        validate_item(item)
    assert f"item {item.seq}" in str(ei.value)
    return ei.value.result


def test_result_codes_match_mav_mission_result():
    assert (
        ms.MISSION_UNSUPPORTED_FRAME,
        ms.MISSION_UNSUPPORTED,
        ms.MISSION_INVALID_PARAM1,
        ms.MISSION_INVALID_PARAM5_X,
        ms.MISSION_INVALID_PARAM6_Y,
        ms.MISSION_INVALID_PARAM7,
    ) == (2, 3, 6, 10, 11, 12)


@pytest.mark.parametrize(
    "item",
    [
        _wp(),
        _wp(frame=ms.FRAME_GLOBAL, alt_m=500.0),
        _wp(frame=ms.FRAME_GLOBAL_INT, lat_deg=-90.0, lon_deg=180.0),
        _wp(lat_deg=90.0, lon_deg=-180.0, alt_m=-10000.0),
        _wp(param1=5.0, param2=2.0, param4=math.nan),  # NaN yaw = keep heading
        MissionItem(0, ms.NAV_TAKEOFF, alt_m=10.0),
        MissionItem(2, ms.NAV_LOITER_TIME, param1=30.0, lat_deg=47.0, lon_deg=8.0, alt_m=15.0),
        MissionItem(3, ms.NAV_RETURN_TO_LAUNCH),
        MissionItem(4, ms.NAV_LAND, lat_deg=47.0, lon_deg=8.0),
        MissionItem(5, ms.DO_JUMP, frame=ms.FRAME_MISSION, param1=1.0, param2=3.0),
        MissionItem(6, ms.DO_CHANGE_SPEED, frame=ms.FRAME_MISSION, param2=8.0),
    ],
)
def test_valid_items_pass(item):
    validate_item(item)


def test_unsupported_command_is_mission_unsupported():
    assert _result(_wp(command=31000)) == ms.MISSION_UNSUPPORTED == 3


@pytest.mark.parametrize("lat", [91.0, -90.5])
def test_latitude_beyond_90_is_invalid_param5_x(lat):
    assert _result(_wp(lat_deg=lat)) == ms.MISSION_INVALID_PARAM5_X


@pytest.mark.parametrize("lon", [181.0, -180.01])
def test_longitude_beyond_180_is_invalid_param6_y(lon):
    assert _result(_wp(lon_deg=lon)) == ms.MISSION_INVALID_PARAM6_Y


@pytest.mark.parametrize("alt", [1e6, -10000.5])
def test_altitude_beyond_10_km_is_invalid_param7(alt):
    assert _result(_wp(alt_m=alt)) == ms.MISSION_INVALID_PARAM7


@pytest.mark.parametrize(
    "field, value, result",
    [
        ("param1", math.inf, ms.MISSION_INVALID_PARAM1),
        ("param2", -math.inf, ms.MISSION_INVALID_PARAM2),
        ("lat_deg", math.nan, ms.MISSION_INVALID_PARAM5_X),
        ("lon_deg", math.nan, ms.MISSION_INVALID_PARAM6_Y),
        ("alt_m", math.nan, ms.MISSION_INVALID_PARAM7),
    ],
)
def test_non_finite_used_field_names_its_param(field, value, result):
    assert _result(_wp(**{field: value})) == result


def test_infinite_param4_is_refused_though_nan_param4_is_allowed():
    assert _result(_wp(param4=math.inf)) == ms.MISSION_INVALID_PARAM4


@pytest.mark.parametrize("command", [ms.NAV_WAYPOINT, ms.NAV_LOITER_TIME])
def test_negative_hold_time_is_refused(command):
    assert _result(_wp(command=command, param1=-1.0)) == ms.MISSION_INVALID_PARAM1


def test_negative_acceptance_radius_is_refused():
    assert _result(_wp(param2=-0.5)) == ms.MISSION_INVALID_PARAM2


@pytest.mark.parametrize("frame", [1, 4, 7, 10, 11])
def test_unsupported_frame_is_unsupported_frame(frame):
    assert _result(_wp(frame=frame)) == ms.MISSION_UNSUPPORTED_FRAME == 2


@pytest.mark.parametrize("target", [-1.0, 2.5])
def test_jump_target_must_be_a_non_negative_index(target):
    item = MissionItem(3, ms.DO_JUMP, frame=ms.FRAME_MISSION, param1=target)
    assert _result(item) == ms.MISSION_INVALID_PARAM1
