"""What real GCSs put in fields a mission command does not use: MAVSDK's Mission plugin
sends NaN (a waypoint's unset hold time, acceptance radius and yaw, DO_CHANGE_SPEED's z),
QGroundControl sends 0. ArduPilot accepts both, and so must the vehicle."""

import math

import pytest

from autopilot import mission as ms

NAN = math.nan


def _ok(item):
    ms.validate_item(item)  # raises MissionItemError on refusal
    return ms.normalise_item(item)


def test_mavsdk_change_speed_item_with_nan_z_is_accepted_and_stored_as_zero():
    # MAVSDK: param1 1 (ground speed), param2 speed, param3 -1, x 0, y 0, z NaN
    it = _ok(ms.MissionItem(2, ms.DO_CHANGE_SPEED, 2, 1.0, 5.0, -1.0, 0.0, 0.0, 0.0, NAN))
    assert (it.param2, it.param3, it.alt_m) == (5.0, 0.0, 0.0)


def test_mavsdk_waypoint_with_nan_hold_radius_and_yaw_keeps_the_yaw_nan():
    it = _ok(ms.MissionItem(1, ms.NAV_WAYPOINT, 6, NAN, NAN, NAN, NAN, -35.36, 149.16, 10.0))
    assert (it.param1, it.param2, it.param3) == (0.0, 0.0, 0.0)
    assert math.isnan(it.param4)  # "keep the yaw mode"
    assert (it.lat_deg, it.lon_deg, it.alt_m) == (-35.36, 149.16, 10.0)


@pytest.mark.parametrize("junk", [NAN, math.inf, -1e30, 7.0])
def test_any_value_in_rtl_fields_is_ignored(junk):
    it = _ok(ms.MissionItem(3, ms.NAV_RETURN_TO_LAUNCH, 6, junk, junk, junk, junk, junk, junk, junk))
    assert (it.param1, it.lat_deg, it.alt_m) == (0.0, 0.0, 0.0)


def test_qgc_zero_filled_items_are_accepted_unchanged():
    wp = ms.MissionItem(1, ms.NAV_WAYPOINT, 3, 0.0, 0.0, 0.0, 0.0, -35.36, 149.16, 20.0)
    assert _ok(wp) == wp


@pytest.mark.parametrize("speed", [-1e9, -3.0, -0.5])
def test_change_speed_item_with_a_meaningless_negative_speed_is_invalid_param2(speed):
    with pytest.raises(ms.MissionItemError) as ei:
        ms.validate_item(ms.MissionItem(2, ms.DO_CHANGE_SPEED, 2, 1.0, speed))
    assert ei.value.result == ms.MISSION_INVALID_PARAM2


@pytest.mark.parametrize("speed", [-1.0, -2.0])
def test_change_speed_item_minus_one_and_minus_two_are_meaningful(speed):
    _ok(ms.MissionItem(2, ms.DO_CHANGE_SPEED, 2, 1.0, speed))


def test_nan_speed_is_refused_because_the_speed_is_used():
    with pytest.raises(ms.MissionItemError) as ei:
        ms.validate_item(ms.MissionItem(2, ms.DO_CHANGE_SPEED, 2, 1.0, NAN))
    assert ei.value.result == ms.MISSION_INVALID_PARAM2
