"""Guidance on the fixed track: geometry (along/cross-track of a geodetic point), the
rate-limited altitude reference the laws fly, and the projection of mission items onto the
track. Pure: no plant, no clock."""
from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot import mission as mi
from autopilot.frames import geodetic_to_ne


@dataclass(frozen=True)
class Track:
    """A straight line through `origin` (lat, lon deg) on `heading_rad` (from north)."""
    origin: tuple[float, float]
    heading_rad: float

    def along_cross(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """(along-track m, cross-track m to the right) of a point."""
        n, e = geodetic_to_ne(self.origin[0], self.origin[1], lat_deg, lon_deg)
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        return n * c + e * s, -n * s + e * c


class AltitudeReference:
    """The altitude the laws are asked to hold (m above home) and its rate (the PID's D-term
    reference). Two ways to move it:
    - `go(target, rate)`: a ramp towards target at `rate` m/s (a step becomes the seed's ramp);
    - `follow(target, climb, max_rate)`: a GCS streaming its own ramp with a climb-rate
      feed-forward; between messages the reference runs on at that rate for at most
      FOLLOW_HOLD_S, a jump larger than that rate allows is ramped at `max_rate`."""

    FOLLOW_HOLD_S = 0.5

    def __init__(self, value_m: float = 0.0) -> None:
        self.value = value_m
        self.target = value_m
        self.rate = 0.5
        self.climb_rate = 0.0
        self._ff = 0.0
        self._ff_left_s = 0.0

    def reset(self, value_m: float) -> None:
        self.value = self.target = value_m
        self.climb_rate = self._ff = self._ff_left_s = 0.0

    def go(self, target_m: float, rate_mps: float) -> None:
        self.target = target_m
        self.rate = rate_mps
        self._ff = self._ff_left_s = 0.0

    def follow(self, target_m: float, climb_mps: float, max_rate_mps: float) -> None:
        climb = max(-max_rate_mps, min(max_rate_mps, climb_mps))
        self.target = target_m
        self.rate = max_rate_mps
        if abs(target_m - self.value) <= max_rate_mps * self.FOLLOW_HOLD_S:
            self.value = target_m           # in step with the stream: take it
        self._ff = climb
        self._ff_left_s = self.FOLLOW_HOLD_S

    def step(self, dt_s: float) -> float:
        if self._ff_left_s > 0.0 and self.value == self.target:
            self._ff_left_s -= dt_s
            self.value += self._ff * dt_s
            self.target = self.value
            self.climb_rate = self._ff
            return self.value
        d = self.target - self.value
        lim = self.rate * dt_s
        step = max(-lim, min(lim, d))
        self.value += step
        self.climb_rate = step / dt_s if dt_s > 0 else 0.0
        return self.value

    @property
    def arrived(self) -> bool:
        return self.value == self.target and self._ff_left_s <= 0.0


@dataclass(frozen=True)
class TrackItem:
    """A mission item as the airship flies it: where along the track it applies (None: at
    once) and the altitude above home it asks for (None: keep)."""
    seq: int
    command: int
    along_m: float | None
    alt_m: float | None
    param1: float = 0.0
    param2: float = 0.0


def item_alt_above_home(item: mi.MissionItem, home_alt_msl_m: float) -> float:
    if item.frame in mi.ABSOLUTE_FRAMES:
        return item.alt_m - home_alt_msl_m
    return item.alt_m


def project(item: mi.MissionItem, track: Track, home_alt_msl_m: float) -> TrackItem:
    """The item on the track (its cross-track offset is dropped; validation bounds it)."""
    along = None
    if item.has_position and item.command in (mi.NAV_WAYPOINT, mi.NAV_LAND, mi.NAV_LOITER_TIME,
                                              mi.NAV_LOITER_UNLIM):
        along = track.along_cross(item.lat_deg, item.lon_deg)[0]
    alt = None
    if item.command in (mi.NAV_WAYPOINT, mi.NAV_TAKEOFF, mi.NAV_LOITER_TIME, mi.NAV_LOITER_UNLIM) \
            and not (item.command != mi.NAV_TAKEOFF and not item.has_position and item.alt_m == 0.0):
        alt = item_alt_above_home(item, home_alt_msl_m)
    return TrackItem(item.seq, item.command, along, alt, item.param1, item.param2)
