"""When a campaign's mission flight ends without finishing: a time limit and a progress watch.

An in-process flight is paced by nothing but the CPU, so a flight that can never finish (a
copter skidding on the ground in a wind its land detector never calls landed, a vehicle that
cannot make way into the wind) would run to any limit at full speed. Two ends, both on the
simulated clock, so a flight stays a pure function of its case:

- the time limit: the mission's path length (home, the takeoff height, each item's position,
  home again for an RTL, the ground for a landing) at WPNAV_SPEED, times TIME_FACTOR, plus
  TIME_MARGIN_S and the items' hold times; MISSION_TIMEOUT_S for a vehicle without WPNAV_SPEED;
  the spec's `campaign.time_limit_s` overrides it.
- no progress: the vehicle has not come PROGRESS_M closer to the current item's target
  (truth position) for `no_progress_s` (NO_PROGRESS_S, or `campaign.no_progress_s`) plus the
  item's hold time. Items that circle or wait without end (LOITER_TURNS, LOITER_UNLIM) and
  items without a target (DO_*) are left to the time limit.

Either end makes the run a failed row (FlightEnded) carrying its reason and the metrics of the
part flown."""

from __future__ import annotations

import math

from autopilot.frames import geodetic_to_ne

MISSION_TIMEOUT_S = 1800.0  # a vehicle without WPNAV_SPEED
TIME_FACTOR = 3.0
TIME_MARGIN_S = 120.0
NO_PROGRESS_S = 60.0
PROGRESS_M = 1.0
LIMIT_KEYS = ("time_limit_s", "no_progress_s")  # the spec's [campaign] keys for these ends

# MAV_CMD numbers (common.xml)
_WAYPOINT, _LOITER_UNLIM, _LOITER_TURNS, _LOITER_TIME, _RTL, _LAND, _TAKEOFF = 16, 17, 18, 19, 20, 21, 22
_ABSOLUTE_FRAMES = (0, 5)  # MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_INT: altitude above sea level


class FlightEnded(RuntimeError):
    """The flight was ended before it finished; `metrics` are those of the part flown."""

    def __init__(self, reason: str, metrics: dict) -> None:
        super().__init__(reason)
        self.metrics = metrics


def item_targets(wpl: list) -> dict[int, tuple[float | None, float | None, float | None]]:
    """seq -> (north m, east m, up m) from home of each item the vehicle flies to; None for a
    component the item leaves where it is (a takeoff's horizontal position, an item without
    lat/lon). Items without a target (DO_*, LOITER_TURNS, LOITER_UNLIM) are absent."""
    home = wpl[0]
    out: dict[int, tuple[float | None, float | None, float | None]] = {}
    for w in wpl[1:]:
        ne = geodetic_to_ne(home.lat_deg, home.lon_deg, w.lat_deg, w.lon_deg) if w.has_position else (None, None)
        alt = w.alt_m - home.alt_m if w.frame in _ABSOLUTE_FRAMES else w.alt_m
        if w.command == _TAKEOFF:
            out[w.seq] = (None, None, alt)
        elif w.command in (_WAYPOINT, _LOITER_TIME):
            out[w.seq] = (ne[0], ne[1], alt)
        elif w.command == _LAND:
            out[w.seq] = (ne[0], ne[1], 0.0)
        elif w.command == _RTL:
            out[w.seq] = (0.0, 0.0, 0.0)
    return out


def hold_s(w) -> float:
    """The time an item holds at its target (a waypoint's or LOITER_TIME's param1 seconds)."""
    return max(0.0, w.param1) if w.command in (_WAYPOINT, _LOITER_TIME) else 0.0


def time_limit_s(wpl: list, speed_mps: float | None) -> float:
    """The derived time limit of the mission (see the module's docstring)."""
    if not speed_mps or speed_mps <= 0.0:
        return MISSION_TIMEOUT_S
    targets = item_targets(wpl)
    here = [0.0, 0.0, 0.0]
    length = 0.0
    for w in wpl[1:]:
        t = targets.get(w.seq)
        if t is None:
            continue
        nxt = [here[i] if t[i] is None else t[i] for i in range(3)]
        length += math.dist(here, nxt)
        here = nxt
    return length / speed_mps * TIME_FACTOR + TIME_MARGIN_S + sum(hold_s(w) for w in wpl[1:])


class ProgressWatch:
    """Feed `update(seq, (n, e, up))` as the flight goes; it returns the reason to end the
    flight once the vehicle has made no progress towards item `seq` for the allowed time."""

    def __init__(self, wpl: list, no_progress_s: float = NO_PROGRESS_S) -> None:
        self.targets = item_targets(wpl)
        self.holds = {w.seq: hold_s(w) for w in wpl[1:]}
        self.allowed_s = no_progress_s
        self.seq = -1
        self.best = math.inf
        self.since_s = 0.0

    def distance(self, seq: int, pos) -> float | None:
        t = self.targets.get(seq)
        if t is None:
            return None
        return math.sqrt(sum((p - q) ** 2 for p, q in zip(pos, t) if q is not None))

    def update(self, seq: int, pos, now_s: float) -> str | None:
        d = self.distance(seq, pos)
        if seq != self.seq:
            self.seq, self.best, self.since_s = seq, math.inf if d is None else d, now_s
            return None
        if d is None:
            return None
        if d < self.best - PROGRESS_M:
            self.best, self.since_s = d, now_s
            return None
        allowed = self.allowed_s + self.holds.get(seq, 0.0)
        if now_s - self.since_s >= allowed:
            return f"no progress towards item {seq} for {allowed:g} s ({d:.1f} m from it, best {self.best:.1f} m)"
        return None
