"""Fence zones (mission type 1) and their plane geometry, for autopilot.geofence: the
MAV_CMD_NAV_FENCE_* items, their checks, the zones they make, and the point-in-zone and
distance-to-edge tests of AC_PolyFence_loader's rules (read, not copied)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.frames import geodetic_to_ne

NAV_FENCE_RETURN_POINT = 5000
NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
NAV_FENCE_CIRCLE_INCLUSION = 5003
NAV_FENCE_CIRCLE_EXCLUSION = 5004
FENCE_COMMANDS = {
    NAV_FENCE_RETURN_POINT,
    NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    NAV_FENCE_CIRCLE_INCLUSION,
    NAV_FENCE_CIRCLE_EXCLUSION,
}
MAX_FENCE_ITEMS = 200


# -- zones ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Polygon:
    inclusion: bool
    vertices: tuple[tuple[float, float], ...]  # (lat, lon) degrees


@dataclass(frozen=True)
class Circle:
    inclusion: bool
    center: tuple[float, float]  # (lat, lon) degrees
    radius_m: float


@dataclass(frozen=True)
class FenceZones:
    """The uploaded fence, in the order it came, plus the optional return point."""

    polygons: tuple[Polygon, ...] = ()
    circles: tuple[Circle, ...] = ()
    return_point: tuple[float, float] | None = None
    items: tuple[mi.MissionItem, ...] = ()

    @property
    def count(self) -> int:
        return len(self.polygons) + len(self.circles)


def _fence_error(item: mi.MissionItem, text: str, result: int = mi.MISSION_INVALID) -> mi.MissionItemError:
    return mi.MissionItemError(f"fence {item.seq}: {text}", result)


def validate_fence_item(item: mi.MissionItem) -> None:
    """Checks one fence item on its own (the polygon structure is checked by `parse_fence`)."""
    if item.command not in FENCE_COMMANDS:
        raise _fence_error(item, f"{mc.command_name(item.command)} is not a fence item", mi.MISSION_UNSUPPORTED)
    for i, v in enumerate((item.param1, item.lat_deg, item.lon_deg)):
        if not math.isfinite(v):
            raise _fence_error(
                item,
                "value is not finite",
                (mi.MISSION_INVALID_PARAM1, mi.MISSION_INVALID_PARAM5_X, mi.MISSION_INVALID_PARAM6_Y)[i],
            )
    if not -90.0 <= item.lat_deg <= 90.0 or (item.lat_deg == 0.0 and item.lon_deg == 0.0):
        raise _fence_error(item, f"latitude {item.lat_deg} invalid", mi.MISSION_INVALID_PARAM5_X)
    if not -180.0 <= item.lon_deg <= 180.0:
        raise _fence_error(item, f"longitude {item.lon_deg} invalid", mi.MISSION_INVALID_PARAM6_Y)
    if item.command in (NAV_FENCE_POLYGON_VERTEX_INCLUSION, NAV_FENCE_POLYGON_VERTEX_EXCLUSION):
        if item.param1 < 3 or item.param1 != int(item.param1) or item.param1 > MAX_FENCE_ITEMS:
            raise _fence_error(
                item, f"polygon vertex count {item.param1:g} must be an integer >= 3", mi.MISSION_INVALID_PARAM1
            )
    if item.command in (NAV_FENCE_CIRCLE_INCLUSION, NAV_FENCE_CIRCLE_EXCLUSION) and not item.param1 > 0:
        raise _fence_error(item, f"circle radius {item.param1:g} m must be positive", mi.MISSION_INVALID_PARAM1)


def parse_fence(items: Sequence[mi.MissionItem]) -> FenceZones:
    """Zones from a complete fence upload; MissionItemError if a polygon is cut short."""
    polygons: list[Polygon] = []
    circles: list[Circle] = []
    ret = None
    i = 0
    while i < len(items):
        it = items[i]
        validate_fence_item(it)
        if it.command in (NAV_FENCE_POLYGON_VERTEX_INCLUSION, NAV_FENCE_POLYGON_VERTEX_EXCLUSION):
            n = int(it.param1)
            group = items[i : i + n]
            if len(group) < n or any(g.command != it.command or g.param1 != it.param1 for g in group):
                raise _fence_error(it, f"polygon needs {n} points")  # the next n items, same count
            for g in group:
                validate_fence_item(g)
            polygons.append(
                Polygon(it.command == NAV_FENCE_POLYGON_VERTEX_INCLUSION, tuple((g.lat_deg, g.lon_deg) for g in group))
            )
            i += n
            continue
        if it.command == NAV_FENCE_RETURN_POINT:
            ret = (it.lat_deg, it.lon_deg)
        else:
            circles.append(Circle(it.command == NAV_FENCE_CIRCLE_INCLUSION, (it.lat_deg, it.lon_deg), it.param1))
        i += 1
    return FenceZones(tuple(polygons), tuple(circles), ret, tuple(items))


# -- plane geometry (NE metres) ---------------------------------------------------------------
def point_in_polygon(p: tuple[float, float], poly: Sequence[tuple[float, float]]) -> bool:
    """Even-odd rule (a point on an edge may land either way)."""
    x, y = p
    inside = False
    n = len(poly)
    for k in range(n):
        x1, y1 = poly[k]
        x2, y2 = poly[(k + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if x < xc:
                inside = not inside
    return inside


def distance_to_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0.0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))


def distance_to_polygon_edge(p: tuple[float, float], poly: Sequence[tuple[float, float]]) -> float:
    return min(distance_to_segment(p, poly[k], poly[(k + 1) % len(poly)]) for k in range(len(poly)))


@dataclass(frozen=True)
class _NeZones:
    polygons: tuple[tuple[bool, tuple[tuple[float, float], ...]], ...]
    circles: tuple[tuple[bool, tuple[float, float], float], ...]


def _to_ne(zones: FenceZones, origin: tuple[float, float]) -> _NeZones:
    o = origin
    polys = tuple(
        (p.inclusion, tuple(geodetic_to_ne(o[0], o[1], la, lo) for la, lo in p.vertices)) for p in zones.polygons
    )
    circles = tuple((c.inclusion, geodetic_to_ne(o[0], o[1], *c.center), c.radius_m) for c in zones.circles)
    return _NeZones(polys, circles)


def zones_breached(ne: _NeZones, p: tuple[float, float], union: bool = False) -> tuple[bool, float]:
    """(outside the allowed area, signed distance: > 0 metres outside, < 0 metres inside),
    with AC_PolyFence_loader's rules: inside every inclusion zone (or any, with `union`) and
    outside every exclusion zone."""
    n_incl = n_outside = 0
    dist = -math.inf
    nearest_outside = math.inf
    for inclusion, poly in ne.polygons:
        d = distance_to_polygon_edge(p, poly)
        inside = point_in_polygon(p, poly)
        if inclusion:
            n_incl += 1
            if inside:
                dist = max(dist, -d)
            else:
                n_outside += 1
                nearest_outside = min(nearest_outside, d)
        else:
            if inside:
                return True, d
            dist = max(dist, -d)
    for inclusion, c, r in ne.circles:
        d = math.hypot(p[0] - c[0], p[1] - c[1])
        if inclusion:
            n_incl += 1
            if d > r:
                n_outside += 1
                nearest_outside = min(nearest_outside, d - r)
            else:
                dist = max(dist, d - r)
        else:
            if d < r:
                return True, r - d
            dist = max(dist, r - d)
    outside = (n_incl > 0 and n_outside == n_incl) if union else n_outside > 0
    if outside:
        return True, nearest_outside
    return False, (0.0 if dist == -math.inf else dist)
