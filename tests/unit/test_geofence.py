"""Geofence geometry and AC_Fence breach logic (pure, no vehicle)."""

from __future__ import annotations

import math

import pytest

from autopilot import geofence as gf
from autopilot import mission as mi
from autopilot.frames import ned_to_geodetic
from autopilot.params import ParamStore

O = (-35.363262, 149.165237)


def ll(n, e):
    lat, lon, _ = ned_to_geodetic(O[0], O[1], 0.0, n, e, 0.0)
    return lat, lon


def poly_items(cmd, corners, start=0):
    return [
        mi.MissionItem(start + k, cmd, 0, float(len(corners)), lat_deg=ll(*c)[0], lon_deg=ll(*c)[1])
        for k, c in enumerate(corners)
    ]


SQUARE = [(-50, -50), (-50, 50), (50, 50), (50, -50)]  # 100 m square round the origin


def fence(items, **params):
    store = ParamStore(gf.FENCE_PARAMS)
    for k, v in {"FENCE_ENABLE": 1, **params}.items():
        store.set(k, v, save=False)
    f = gf.Fence(store)
    f.set_zones(gf.parse_fence(items))
    f.bind(O)
    return f


def at(n, e, alt=10.0, home=(0.0, 0.0)):
    return gf.Position((n, e), home, alt)


def test_point_in_polygon_and_edge_distance():
    sq = [(-50.0, -50.0), (-50.0, 50.0), (50.0, 50.0), (50.0, -50.0)]
    assert gf.point_in_polygon((0.0, 0.0), sq)
    assert not gf.point_in_polygon((60.0, 0.0), sq)
    assert gf.point_in_polygon((49.0, -49.0), sq)
    assert gf.distance_to_polygon_edge((40.0, 0.0), sq) == pytest.approx(10.0)
    concave = [(0, 0), (0, 100), (100, 100), (100, 60), (20, 60), (20, 40), (100, 40), (100, 0)]
    assert not gf.point_in_polygon((50.0, 50.0), concave)  # in the notch
    assert gf.point_in_polygon((50.0, 20.0), concave)


def test_inclusion_polygon_breach_is_fresh_once_and_clears_with_text():
    f = fence(poly_items(gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION, SQUARE), FENCE_TYPE=gf.POLYGON)
    assert f.check(at(0, 0), 0) == 0
    assert f.check(at(55, 0), 1000) == gf.POLYGON
    assert f.take_messages() == ["Polygon fence breached"]
    assert f.breach_distance(gf.POLYGON) == pytest.approx(5.0, abs=0.05)
    assert f.check(at(60, 0), 1040) == 0  # same breach, not fresh
    st = f.status()
    assert (st.breach_status, st.breach_count, st.breach_type, st.breach_time_ms) == (1, 1, gf.BREACH_BOUNDARY, 1000)
    assert f.check(at(10, 0), 2000) == 0
    assert f.take_messages() == ["Fence breach cleared"]
    assert f.status().breach_status == 0 and f.status().breach_count == 1


def test_exclusion_zones_and_circles():
    items = poly_items(gf.NAV_FENCE_POLYGON_VERTEX_EXCLUSION, [(10, 10), (10, 20), (20, 20), (20, 10)])
    c = ll(-30, -30)
    items.append(mi.MissionItem(4, gf.NAV_FENCE_CIRCLE_EXCLUSION, 0, 5.0, lat_deg=c[0], lon_deg=c[1]))
    f = fence(items, FENCE_TYPE=gf.POLYGON)
    assert f.check(at(0, 0), 0) == 0  # no inclusion zone: everywhere else allowed
    assert f.check(at(15, 15), 10) == gf.POLYGON
    f.check(at(0, 0), 20)
    assert f.check(at(-31, -29), 30) == gf.POLYGON  # inside the 5 m circle
    f.check(at(0, 0), 40)
    assert f.check(at(-36, -30), 50) == 0  # 6 m from its centre


def test_inclusion_zones_intersect_unless_union_option():
    a = poly_items(gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION, [(0, 0), (0, 100), (100, 100), (100, 0)])
    c = ll(0, 0)
    items = a + [mi.MissionItem(4, gf.NAV_FENCE_CIRCLE_INCLUSION, 0, 30.0, lat_deg=c[0], lon_deg=c[1])]
    inter = fence(items, FENCE_TYPE=gf.POLYGON)
    assert inter.outside(at(50, 50), gf.POLYGON)  # in the square, outside the circle
    assert not inter.outside(at(10, 10), gf.POLYGON)
    union = fence(items, FENCE_TYPE=gf.POLYGON, FENCE_OPTIONS=gf.OPTION_INCLUSION_UNION)
    assert not union.outside(at(50, 50), gf.POLYGON)
    assert not union.outside(at(-20, 0), gf.POLYGON)  # in the circle only
    assert union.outside(at(-50, -50), gf.POLYGON)


def test_altitude_and_home_circle_fences_with_backup_and_margin():
    f = fence([], FENCE_TYPE=gf.ALT_MAX | gf.CIRCLE, FENCE_ALT_MAX=30, FENCE_RADIUS=100, FENCE_MARGIN=3)
    assert f.check(at(0, 0, 28), 0) == 0
    assert f.margin_breaches == gf.ALT_MAX
    assert f.check(at(0, 0, 30.5), 40) == gf.ALT_MAX
    assert f.check(at(0, 0, 45), 80) == 0  # under the backup fence (30.5 + 20)
    assert f.check(at(0, 0, 51), 120) == gf.ALT_MAX  # past it: fresh breach
    assert f.breach_count == 2
    assert f.check(at(101, 0, 20), 160) == gf.CIRCLE
    assert f.status().breach_type == gf.BREACH_BOUNDARY
    assert f.check(at(101, 0, 20, home=(50, 0)), 200) == 0  # circle is centred on home
    assert f.take_messages() == [
        "Max Alt fence breached",
        "Max Alt fence breached",
        "Circle fence breached",
        "Fence breach cleared",
    ]


def test_floor_enables_itself_above_min_alt_and_off_when_landing():
    f = fence([], FENCE_TYPE=gf.ALT_MIN, FENCE_ALT_MIN=5, FENCE_MARGIN=2)
    assert f.check(at(0, 0, 1), 0) == 0 and not f.enabled() & gf.ALT_MIN
    f.check(at(0, 0, 8), 40)
    assert f.enabled() & gf.ALT_MIN
    assert "Min Alt fence enabled (auto enable)" in f.take_messages()
    assert f.check(at(0, 0, 4), 80) == gf.ALT_MIN
    assert f.status().breach_type == gf.BREACH_MINALT
    f.check(at(0, 0, 4), 120, landing_or_landed=True)
    assert not f.enabled() & gf.ALT_MIN and f.breaches == 0


def test_enable_command_and_parameter():
    f = fence(poly_items(gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION, SQUARE), FENCE_ENABLE=0)
    assert f.enabled() == 0 and f.check(at(80, 0), 0) == 0
    assert f.enable(True, gf.ALL_FENCES) == gf.ALT_MAX | gf.CIRCLE | gf.POLYGON
    assert f.check(at(80, 0), 40) == gf.POLYGON
    f.enable(False)
    assert f.breaches == 0 and f.enabled() == 0


def test_prearm_messages():
    f = fence(poly_items(gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION, SQUARE), FENCE_TYPE=gf.POLYGON)
    assert f.prearm_failure(at(0, 0, 0)) is None
    assert f.prearm_failure(at(70, 0, 0)) == "PreArm: vehicle outside fence"
    assert f.prearm_failure(None) == "PreArm: Fence requires position"
    g = fence([], FENCE_TYPE=gf.CIRCLE, FENCE_RADIUS=30, FENCE_MARGIN=10)
    assert g.prearm_failure(at(0, 0, 0)) is None
    h = fence([], FENCE_TYPE=gf.POLYGON)
    assert h.prearm_failure(at(0, 0, 0)) == "PreArm: Fences enabled, but none selected"
    k = fence([], FENCE_TYPE=gf.ALT_MAX, FENCE_ALT_MAX=10, FENCE_ALT_MIN=5, FENCE_MARGIN=3)
    assert k.prearm_failure(at(0, 0, 0)) == "PreArm: FENCE_MARGIN too big"


def test_parse_refuses_short_polygons_and_bad_circles():
    items = poly_items(gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION, SQUARE)[:3]
    with pytest.raises(mi.MissionItemError, match="polygon needs 4 points"):
        gf.parse_fence(items)
    bad = [mi.MissionItem(0, gf.NAV_FENCE_CIRCLE_INCLUSION, 0, -5.0, lat_deg=O[0], lon_deg=O[1])]
    with pytest.raises(mi.MissionItemError, match="radius") as e:
        gf.parse_fence(bad)
    assert e.value.result == mi.MISSION_INVALID_PARAM1
    with pytest.raises(mi.MissionItemError) as e:
        gf.parse_fence([mi.MissionItem(0, 16, 0, lat_deg=O[0], lon_deg=O[1])])
    assert e.value.result == mi.MISSION_UNSUPPORTED and "MAV_CMD_NAV_WAYPOINT" in str(e.value)
    z = gf.parse_fence(
        poly_items(gf.NAV_FENCE_POLYGON_VERTEX_INCLUSION, SQUARE)
        + [mi.MissionItem(4, gf.NAV_FENCE_RETURN_POINT, 0, lat_deg=O[0], lon_deg=O[1])]
    )
    assert (len(z.polygons), len(z.circles), z.return_point) == (1, 0, O)


@pytest.mark.parametrize(
    "action,dist,landed,expect",
    [
        (gf.REPORT_ONLY, 5, False, ()),
        (gf.RTL_AND_LAND, 5, False, ("RTL", "LAND")),
        (gf.RTL_AND_LAND, 150, False, ("LAND",)),
        (gf.ALWAYS_LAND, 5, False, ("LAND",)),
        (gf.SMART_RTL, 5, False, ("SMART_RTL", "RTL", "LAND")),
        (gf.BRAKE, 5, False, ("BRAKE", "LAND")),
        (gf.SMART_RTL_OR_LAND, 5, False, ("SMART_RTL", "LAND")),
        (gf.RTL_AND_LAND, 5, True, ("DISARM",)),
    ],
)
def test_breach_response_is_arducopter_fence_check(action, dist, landed, expect):
    assert gf.breach_response(action, dist, landed) == expect


def test_fence_names_read_as_arducopter():
    assert gf.fence_names(gf.POLYGON) == "Polygon fence"
    assert gf.fence_names(gf.ALT_MAX | gf.CIRCLE) == "Max Alt and Circle fences"
    assert gf.fence_names(gf.ALT_MAX | gf.CIRCLE | gf.ALT_MIN) == "Max Alt, Circle and Min Alt fences"
    assert math.isclose(gf.GIVE_UP_DISTANCE_M, 100.0)
