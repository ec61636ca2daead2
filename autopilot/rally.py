"""Rally points (mission type 2) and the RTL destination, as ArduPilot's AP_Rally chooses it
(`calc_best_rally_or_home_location`, `find_nearest_rally_point`, read not copied):

- the nearest rally point that is valid (for a copter: inside the enabled fence), unless every
  rally point is further than RALLY_LIMIT_KM (0 = no limit), then home;
- with RALLY_INCL_HOME 1 (a copter's default) home wins when it is nearer than that rally point.

Rally items are MAV_CMD_NAV_RALLY_POINT (5100) with a location; their altitude is above home
unless the frame is absolute. Pure: positions in NE metres from one origin, altitudes above home.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.params import ParamSpec, int_spec

NAV_RALLY_POINT = 5100
MAX_RALLY_POINTS = 100

RALLY_PARAMS: list[ParamSpec] = [
    ParamSpec("RALLY_LIMIT_KM", 0.3, 0.0, 1000.0, "km", "use home when every rally point is further than this; 0 off"),
    int_spec("RALLY_INCL_HOME", 1, 0, 1, "1: home counts as a rally point when it is nearer"),
    int_spec("RALLY_TOTAL", 0, 0, MAX_RALLY_POINTS, "number of rally points stored (read only)"),
]


def validate_rally_item(item: mi.MissionItem) -> None:
    """MissionItemError unless the item is a usable rally point."""
    if item.command != NAV_RALLY_POINT:
        raise mi.MissionItemError(
            f"rally item {item.seq}: {mc.command_name(item.command)} is not a rally point", mi.MISSION_UNSUPPORTED
        )
    if item.frame not in mi.ABSOLUTE_FRAMES | mi.RELATIVE_FRAMES:
        raise mi.MissionItemError(
            f"rally item {item.seq}: frame {item.frame} not supported", mi.MISSION_UNSUPPORTED_FRAME
        )
    for v, res in (
        (item.lat_deg, mi.MISSION_INVALID_PARAM5_X),
        (item.lon_deg, mi.MISSION_INVALID_PARAM6_Y),
        (item.alt_m, mi.MISSION_INVALID_PARAM7),
    ):
        if not math.isfinite(v):
            raise mi.MissionItemError(f"rally item {item.seq}: position is not finite", res)
    if not -90.0 <= item.lat_deg <= 90.0 or (item.lat_deg == 0.0 and item.lon_deg == 0.0):
        raise mi.MissionItemError(
            f"rally item {item.seq}: latitude {item.lat_deg} invalid", mi.MISSION_INVALID_PARAM5_X
        )
    if not -180.0 <= item.lon_deg <= 180.0:
        raise mi.MissionItemError(
            f"rally item {item.seq}: longitude {item.lon_deg} invalid", mi.MISSION_INVALID_PARAM6_Y
        )
    if abs(item.alt_m) > mi.MAX_ALT_M:
        raise mi.MissionItemError(
            f"rally item {item.seq}: altitude {item.alt_m} m out of range", mi.MISSION_INVALID_PARAM7
        )


@dataclass(frozen=True)
class ReturnTarget:
    """Where RTL goes: NE metres, altitude above home (m; None = home's own RTL_ALT rules),
    and which rally point (index) or None for home."""

    ne_m: tuple[float, float]
    alt_m: float | None
    rally_index: int | None


def best_return(
    current_ne: tuple[float, float],
    home_ne: tuple[float, float],
    points: Sequence[tuple[float, float, float]],
    limit_km: float,
    include_home: bool,
    is_valid: Callable[[tuple[float, float, float]], bool] = lambda p: True,
) -> ReturnTarget:
    """The RTL destination from `points` (NE m, altitude above home m)."""
    best, best_d = None, -1.0
    for i, p in enumerate(points):
        d = math.hypot(p[0] - current_ne[0], p[1] - current_ne[1])
        if is_valid(p) and (best_d < 0 or d < best_d):
            best, best_d = i, d
    home = ReturnTarget(home_ne, None, None)
    if best is None or (limit_km > 0 and best_d > limit_km * 1000.0):
        return home
    d_home = math.hypot(home_ne[0] - current_ne[0], home_ne[1] - current_ne[1])
    if include_home and d_home <= best_d:
        return home
    p = points[best]
    return ReturnTarget((p[0], p[1]), p[2], best)
