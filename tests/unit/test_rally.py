"""Rally-point selection as AP_Rally: nearest valid point, RALLY_LIMIT_KM, RALLY_INCL_HOME."""

from __future__ import annotations

import pytest

from autopilot import mission as mi
from autopilot import rally


def test_nearest_rally_point_wins_when_nearer_than_home():
    pts = [(200.0, 0.0, 20.0), (50.0, 50.0, 15.0)]
    t = rally.best_return((60.0, 60.0), (0.0, 0.0), pts, 0.3, True)
    assert t.rally_index == 1 and t.ne_m == (50.0, 50.0) and t.alt_m == 15.0


def test_home_when_nearer_and_included():
    t = rally.best_return((10.0, 0.0), (0.0, 0.0), [(50.0, 0.0, 10.0)], 0.3, True)
    assert t.rally_index is None and t.ne_m == (0.0, 0.0)
    t = rally.best_return((10.0, 0.0), (0.0, 0.0), [(50.0, 0.0, 10.0)], 0.3, False)
    assert t.rally_index == 0


def test_limit_km_sends_home_when_every_point_is_far():
    pts = [(2000.0, 0.0, 10.0)]
    assert rally.best_return((1000.0, 0.0), (0.0, 0.0), pts, 0.3, False).rally_index is None
    assert rally.best_return((1000.0, 0.0), (0.0, 0.0), pts, 0.0, False).rally_index == 0
    assert rally.best_return((1000.0, 0.0), (0.0, 0.0), pts, 2.0, False).rally_index == 0


def test_invalid_points_are_skipped():
    pts = [(10.0, 0.0, 10.0), (90.0, 0.0, 10.0)]
    t = rally.best_return((0.0, 0.0), (-500.0, 0.0), pts, 0, True, is_valid=lambda p: p[0] > 50)
    assert t.rally_index == 1


def test_rally_item_validation():
    rally.validate_rally_item(mi.MissionItem(0, rally.NAV_RALLY_POINT, 3, lat_deg=-35.0, lon_deg=149.0, alt_m=20))
    with pytest.raises(mi.MissionItemError) as e:
        rally.validate_rally_item(mi.MissionItem(0, 16, 3, lat_deg=-35.0, lon_deg=149.0))
    assert e.value.result == mi.MISSION_UNSUPPORTED
    with pytest.raises(mi.MissionItemError) as e:
        rally.validate_rally_item(mi.MissionItem(0, rally.NAV_RALLY_POINT, 3, lat_deg=95.0, lon_deg=149.0))
    assert e.value.result == mi.MISSION_INVALID_PARAM5_X
