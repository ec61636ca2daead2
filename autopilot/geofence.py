"""Geofence in the AC_Fence spirit (pure: positions in, breaches and decisions out).

Behaviour follows ArduPilot's `libraries/AC_Fence/AC_Fence.cpp`, `AC_PolyFence_loader.cpp` and
`ArduCopter/fence.cpp` (4.5/4.6; read, not copied):

- FENCE_TYPE bits: 1 maximum altitude, 2 circle centred on home (FENCE_RADIUS), 4 the
  uploaded inclusion/exclusion polygons and circles, 8 minimum altitude. FENCE_ENABLE turns on
  every configured fence except the floor, which enables itself once the vehicle is
  FENCE_MARGIN above FENCE_ALT_MIN and is switched off while landing.
- The uploaded fence (mission type 1) is a list of MAV_CMD_NAV_FENCE_* items: polygon vertices
  (param1 = vertex count of their polygon, consecutive), circles (param1 = radius m) and a
  return point. The vehicle is outside when it is outside any inclusion zone (their
  intersection, or their union with FENCE_OPTIONS bit 1) or inside any exclusion zone.
- A breach of the altitude or circle fence re-arms a backup fence 20 m further out, so that
  flying on outwards raises a fresh breach; FENCE_MARGIN marks margin breaches.
- FENCE_ACTION (ArduCopter numbers): 0 report only, 1 RTL or land, 2 always land, 3 SmartRTL or
  RTL or land, 4 brake or land, 5 SmartRTL or land. More than 100 m outside, the copter lands;
  on the ground (or with manual throttle at zero) it disarms. `breach_response` returns the
  modes to try in order; the vehicle takes the first one it has.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.fence_zones import (  # noqa: F401
    FENCE_COMMANDS,
    MAX_FENCE_ITEMS,
    NAV_FENCE_CIRCLE_EXCLUSION,
    NAV_FENCE_CIRCLE_INCLUSION,
    NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    NAV_FENCE_RETURN_POINT,
    Circle,
    FenceZones,
    Polygon,
    _NeZones,
    _to_ne,
    distance_to_polygon_edge,
    distance_to_segment,
    parse_fence,
    point_in_polygon,
    validate_fence_item,
    zones_breached,
)
from autopilot.params import ParamSpec, int_spec

# FENCE_TYPE bits (AC_Fence.h)
ALT_MAX, CIRCLE, POLYGON, ALT_MIN = 1, 2, 4, 8
ARMING_FENCES = ALT_MAX | CIRCLE | POLYGON
ALL_FENCES = ARMING_FENCES | ALT_MIN
_NAMES = ((ALT_MAX, "Max Alt"), (CIRCLE, "Circle"), (POLYGON, "Polygon"), (ALT_MIN, "Min Alt"))

# FENCE_ACTION, ArduCopter's numbers
REPORT_ONLY, RTL_AND_LAND, ALWAYS_LAND, SMART_RTL, BRAKE, SMART_RTL_OR_LAND = range(6)
GIVE_UP_DISTANCE_M = 100.0  # AC_FENCE_GIVE_UP_DISTANCE: further out than this, land
BACKUP_DISTANCE_M = 20.0  # AC_FENCE_*_BACKUP_DISTANCE for a copter
OPTION_INCLUSION_UNION = 2  # FENCE_OPTIONS bit 1
CHECK_PERIOD_US = 40_000  # ArduCopter checks the fence at 25 Hz

# FENCE_BREACH (MAVLink) for FENCE_STATUS.breach_type
BREACH_NONE, BREACH_MINALT, BREACH_MAXALT, BREACH_BOUNDARY = 0, 1, 2, 3
MITIGATE_UNKNOWN = 0

# fence item commands (MAV_CMD, common.xml)

FENCE_PARAMS: list[ParamSpec] = [
    int_spec("FENCE_ENABLE", 0, 0, 1, "1 enables the configured fences (the floor once above it)"),
    int_spec("FENCE_TYPE", 7, 0, 15, "bits: 1 max alt, 2 circle on home, 4 polygons/circles, 8 min alt"),
    int_spec(
        "FENCE_ACTION", 1, 0, 5, "0 report, 1 RTL or land, 2 land, 3 SmartRTL/RTL/land, 4 brake/land, 5 SmartRTL/land"
    ),
    ParamSpec("FENCE_ALT_MAX", 100.0, 10.0, 1000.0, "m", "maximum altitude above home"),
    ParamSpec("FENCE_ALT_MIN", -10.0, -100.0, 100.0, "m", "minimum altitude above home"),
    ParamSpec("FENCE_RADIUS", 300.0, 30.0, 10000.0, "m", "radius of the circle fence around home"),
    ParamSpec("FENCE_MARGIN", 2.0, 0.0, 10.0, "m", "distance to keep from the fence"),
    int_spec("FENCE_OPTIONS", 0, 0, 7, "bit 1: allowed area is the union of the inclusion zones"),
    int_spec("FENCE_TOTAL", 0, 0, MAX_FENCE_ITEMS, "number of fence items stored (read only)"),
]


def fence_names(mask: int) -> str:
    """ArduPilot's wording: "Polygon fence", "Max Alt and Circle fences", ..."""
    names = [n for bit, n in _NAMES if mask & bit]
    if not names:
        return ""
    text = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    return text + (" fences" if len(names) > 1 else " fence")


# -- the fence ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class FenceStatus:
    """What FENCE_STATUS carries."""

    breach_status: int
    breach_count: int
    breach_type: int
    breach_time_ms: int
    breach_mitigation: int = MITIGATE_UNKNOWN


@dataclass(frozen=True)
class Position:
    """Where the vehicle is, as the fence needs it: NE metres from the origin the zones are
    bound to, NE of home, altitude above home (m)."""

    ne_m: tuple[float, float]
    home_ne_m: tuple[float, float]
    alt_m: float


class Fence:
    """Fence state for one vehicle; reads the FENCE_* parameters at every check."""

    def __init__(self, params) -> None:
        self.params = params
        self.zones = FenceZones()
        self._origin: tuple[float, float] | None = None
        self._ne = _NeZones((), ())
        self._enabled = 0  # bitmask of enabled fence types
        self._last_enable_param: float | None = None
        self.breaches = 0
        self.margin_breaches = 0
        self.breach_count = 0
        self.breach_time_ms = 0
        self.distances: dict[int, float] = {}
        self._backup: dict[int, float] = {}  # by fence bit: the value a repeated breach counts at
        self._floor_manual: bool | None = None
        self.messages: list[str] = []  # NOTICE texts since the last `take_messages`
        self._sync_enable()

    # -- configuration --------------------------------------------------------------------------
    def set_zones(self, zones: FenceZones) -> None:
        self.zones = zones
        self._origin = None

    def bind(self, origin_lat_lon: tuple[float, float]) -> None:
        """Express the zones in NE metres from the vehicle's origin (cached)."""
        if self._origin != origin_lat_lon:
            self._origin = origin_lat_lon
            self._ne = _to_ne(self.zones, origin_lat_lon)

    def configured(self) -> int:
        return int(self.params["FENCE_TYPE"])

    def present(self) -> int:
        mask = CIRCLE | ALT_MIN | ALT_MAX
        if self.zones.count > 0:
            mask |= POLYGON
        return self.configured() & mask

    def _sync_enable(self) -> None:
        en = self.params["FENCE_ENABLE"]
        if en != self._last_enable_param:
            self._last_enable_param = en
            self._enabled = (self.configured() & ~ALT_MIN) if en else 0
            if not en:
                self.breaches = 0

    def enabled(self) -> int:
        """Bitmask of the fences that are enabled and present."""
        self._sync_enable()
        return self._enabled & self.present()

    def is_enabled(self) -> bool:
        self._sync_enable()
        return self._enabled != 0

    def enable(self, value: bool, types: int = ALL_FENCES, manual_floor: bool = True) -> int:
        """Enable or disable the configured fences in `types`; returns the bits changed
        (MAV_CMD_DO_FENCE_ENABLE and the FENCE_ENABLE parameter land here)."""
        self._sync_enable()
        fences = self.configured() & types
        new = (self._enabled | fences) if value else (self._enabled & ~fences)
        if manual_floor and fences & ALT_MIN:
            self._floor_manual = value
        changed = self._enabled ^ new
        self._enabled = new
        if not value:
            self.breaches &= ~changed
            self.margin_breaches &= ~changed
        return changed

    # -- checks -----------------------------------------------------------------------------------
    def take_messages(self) -> list[str]:
        out, self.messages = self.messages, []
        return out

    def _record(self, bit: int, now_ms: int) -> None:
        if not self.breaches:
            self.breach_time_ms = now_ms
        self.breach_count = min(self.breach_count + 1, 65500)
        self.breaches |= bit

    def _check_limit(self, bit: int, value: float, limit: float, upper: bool, now_ms: int) -> bool:
        """One AC_Fence limit (the altitude ceiling, the floor, the home circle): `value` is out
        at or beyond `limit` (above it if `upper`, else below). A breach recorded, it counts
        again only BACKUP_DISTANCE_M further out, until the vehicle is back inside."""

        def beyond(a: float, b: float) -> bool:
            return a >= b if upper else a <= b

        self.distances[bit] = value - limit if upper else limit - value
        if beyond(value, limit):
            backup = self._backup.get(bit, 0.0)
            if not self.breaches & bit or (backup and beyond(value, backup)):
                self._record(bit, now_ms)
                self._backup[bit] = value + BACKUP_DISTANCE_M if upper else value - BACKUP_DISTANCE_M
                return True
            return False
        margin = self.params["FENCE_MARGIN"]
        self._margin(bit, beyond(value, limit - margin if upper else limit + margin))
        if self.breaches & bit:
            self.breaches &= ~bit
            self._backup[bit] = 0.0
        return False

    def _check_circle(self, pos: Position, now_ms: int) -> bool:
        d = math.hypot(pos.ne_m[0] - pos.home_ne_m[0], pos.ne_m[1] - pos.home_ne_m[1])
        return self._check_limit(CIRCLE, d, self.params["FENCE_RADIUS"], True, now_ms)

    def _check_polygon(self, pos: Position, now_ms: int) -> bool:
        union = bool(int(self.params["FENCE_OPTIONS"]) & OPTION_INCLUSION_UNION)
        out, dist = zones_breached(self._ne, pos.ne_m, union)
        self.distances[POLYGON] = dist if out else -abs(dist) if dist else 0.0
        if out:
            if not self.breaches & POLYGON:
                self._record(POLYGON, now_ms)
                return True
            return False
        self._margin(POLYGON, dist < 0 and abs(dist) < self.params["FENCE_MARGIN"])
        self.breaches &= ~POLYGON
        return False

    def _margin(self, bit: int, inside_margin: bool) -> None:
        if inside_margin:
            self.margin_breaches |= bit
        else:
            self.margin_breaches &= ~bit

    def check(self, pos: Position, now_ms: int, landing_or_landed: bool = False) -> int:
        """One AC_Fence::check: returns the bitmask of fresh breaches. Adds "... fence
        breached" / "Fence breach cleared" / floor auto-enable texts to `messages`."""
        had = self.breaches
        self.breaches &= self.configured()
        if landing_or_landed and self._floor_manual is not True:
            if self._enabled & ALT_MIN:
                self._enabled &= ~ALT_MIN
                self.breaches &= ~ALT_MIN
        en = self.enabled()
        new = 0
        if en & ALT_MAX and self._check_limit(ALT_MAX, pos.alt_m, self.params["FENCE_ALT_MAX"], True, now_ms):
            new |= ALT_MAX
        if en & ALT_MIN and self._check_limit(ALT_MIN, pos.alt_m, self.params["FENCE_ALT_MIN"], False, now_ms):
            new |= ALT_MIN
        if (
            self.configured() & ALT_MIN
            and not en & ALT_MIN
            and not landing_or_landed
            and (self.params["FENCE_ENABLE"] or self._enabled)
            and self._floor_manual is not False
            and pos.alt_m >= self.params["FENCE_ALT_MIN"] + self.params["FENCE_MARGIN"]
        ):
            self._enabled |= ALT_MIN
            self.messages.append("Min Alt fence enabled (auto enable)")
        if en & CIRCLE and self._check_circle(pos, now_ms):
            new |= CIRCLE
        if en & POLYGON and self._check_polygon(pos, now_ms):
            new |= POLYGON
        self.breaches &= self.enabled() | new
        if new:
            self.messages.append(f"{fence_names(new)} breached")
        elif had and not self.breaches:
            self.messages.append("Fence breach cleared")
        return new

    def breach_distance(self, mask: int) -> float:
        """Largest distance outside (m) over the fences in `mask`; negative inside."""
        vals = [self.distances[b] for b in (ALT_MAX, ALT_MIN, CIRCLE, POLYGON) if mask & b and b in self.distances]
        return max(vals) if vals else 0.0

    def prearm_failure(self, pos: Position | None) -> str | None:
        """The ArduPilot pre-arm failures of a fence that is enabled, or None."""
        p = self.params
        if not self.is_enabled() or not self.configured():
            return None
        if not self.present():
            return "PreArm: Fences enabled, but none selected"
        if self.configured() & (CIRCLE | POLYGON) and pos is None:
            return "PreArm: Fence requires position"
        if self.configured() & CIRCLE and p["FENCE_RADIUS"] < p["FENCE_MARGIN"]:
            return "PreArm: Circle FENCE_MARGIN is greater than FENCE_RADIUS"
        for c in self.zones.circles:
            if c.inclusion and c.radius_m < p["FENCE_MARGIN"]:
                return "PreArm: Polygon fence margin is greater than inclusion circle radius"
        if p["FENCE_ALT_MAX"] < p["FENCE_ALT_MIN"]:
            return "PreArm: FENCE_ALT_MAX < FENCE_ALT_MIN"
        if p["FENCE_ALT_MAX"] - p["FENCE_ALT_MIN"] <= 2.0 * p["FENCE_MARGIN"]:
            return "PreArm: FENCE_MARGIN too big"
        if pos is not None and self.outside(pos, self.enabled() & ARMING_FENCES):
            return "PreArm: vehicle outside fence"
        return None

    def outside(self, pos: Position, mask: int) -> int:
        """Which of the fences in `mask` the position is outside (no state change)."""
        p = self.params
        out = 0
        if mask & ALT_MAX and pos.alt_m >= p["FENCE_ALT_MAX"]:
            out |= ALT_MAX
        if mask & ALT_MIN and pos.alt_m <= p["FENCE_ALT_MIN"]:
            out |= ALT_MIN
        if (
            mask & CIRCLE
            and math.hypot(pos.ne_m[0] - pos.home_ne_m[0], pos.ne_m[1] - pos.home_ne_m[1]) >= p["FENCE_RADIUS"]
        ):
            out |= CIRCLE
        if mask & POLYGON and self.zones.count:
            union = bool(int(p["FENCE_OPTIONS"]) & OPTION_INCLUSION_UNION)
            if zones_breached(self._ne, pos.ne_m, union)[0]:
                out |= POLYGON
        return out

    def destination_ok(self, pos: Position) -> bool:
        """AC_Fence::check_destination_within_fence: is a point inside every enabled fence?"""
        return self.outside(pos, self.enabled()) == 0

    def status(self) -> FenceStatus:
        b = self.breaches
        kind = BREACH_NONE
        if b & ALT_MIN:
            kind = BREACH_MINALT
        if b & ALT_MAX:
            kind = BREACH_MAXALT
        if b & (CIRCLE | POLYGON):
            kind = BREACH_BOUNDARY
        return FenceStatus(int(b != 0), self.breach_count, kind, self.breach_time_ms)


# FENCE_ACTION, ArduPlane's numbers (ArduPlane/fence.cpp): 0 report, 1 RTL, 6 GUIDED to the
# fence return point (home without one), 7 the same with throttle pass-through; 2-5 report only
PLANE_RTL, PLANE_GUIDED, PLANE_GUIDED_THR_PASS = 1, 6, 7
PLANE_FENCE_ACTION = ParamSpec(
    "FENCE_ACTION", 1, 0, 7, "", "0 report, 1 RTL, 6 guided to the return point, 7 guided (throttle pass)", integer=True
)


def plane_breach_response(action: int, breach_distance_m: float, landed: bool, **_ignored) -> tuple[str, ...]:
    """What ArduPlane's fence_check does with a fresh breach: RTL, GUIDED, or only report."""
    if action == PLANE_RTL:
        return ("RTL",)
    if action in (PLANE_GUIDED, PLANE_GUIDED_THR_PASS):
        return ("GUIDED",)
    return ()


def breach_response(
    action: int,
    breach_distance_m: float,
    landed: bool,
    manual_throttle_zero: bool = False,
    alt_max_breached: bool = False,
) -> tuple[str, ...]:
    """What ArduCopter's fence_check does with a fresh breach: () to only report, ("DISARM",)
    on the ground, else mode role names to try in order ("RTL", "LAND", "SMART_RTL", "BRAKE")."""
    if action == REPORT_ONLY:
        return ()
    if landed or (manual_throttle_zero and not alt_max_breached):
        return ("DISARM",)
    if breach_distance_m > GIVE_UP_DISTANCE_M:
        return ("LAND",)
    return {
        ALWAYS_LAND: ("LAND",),
        SMART_RTL: ("SMART_RTL", "RTL", "LAND"),
        BRAKE: ("BRAKE", "LAND"),
        SMART_RTL_OR_LAND: ("SMART_RTL", "LAND"),
    }.get(action, ("RTL", "LAND"))
