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
        self.shaper: KinematicShaper | None = None  # set: streamed targets are shaped
        self.ff_gain = 1.0  # the share of the shaped velocity handed to the laws as climb_rate
        self._shaping = False
        self._stream = value_m
        self.shaped: tuple[float, float] | None = None  # (climb m/s, accel m/s^2) while shaping

    def reset(self, value_m: float) -> None:
        self.value = self.target = value_m
        self.climb_rate = self._ff = self._ff_left_s = 0.0
        self._shaping = False
        self.shaped = None

    def go(self, target_m: float, rate_mps: float) -> None:
        self.target = target_m
        self.rate = rate_mps
        self._ff = self._ff_left_s = 0.0
        self._shaping = False
        self.shaped = None

    def follow(self, target_m: float, climb_mps: float, max_rate_mps: float) -> None:
        climb = max(-max_rate_mps, min(max_rate_mps, climb_mps))
        self.rate = max_rate_mps
        self._ff = climb
        self._ff_left_s = self.FOLLOW_HOLD_S
        if self.shaper is not None:
            if not getattr(self, "_shaping", False):
                self.shaper.start(self.value, self.climb_rate)
                self._shaping = True
            self._stream = target_m
            self.target = target_m
            return
        self.target = target_m
        if abs(target_m - self.value) <= max_rate_mps * self.FOLLOW_HOLD_S:
            self.value = target_m  # in step with the stream: take it

    def step(self, dt_s: float, h_now_m: float | None = None) -> float:
        """Advance the reference by dt_s; h_now_m (the vehicle's altitude) keeps a shaped
        reference within the shaper's leash of the vehicle, as ArduPilot limits its position
        error, so a vehicle that lags is not asked to catch up the whole way at once."""
        if getattr(self, "_shaping", False):
            if self.shaper is not None:
                return self._step_shaped(dt_s, h_now_m)
            self._shaping, self.shaped = False, None  # shaping turned off mid-stream: raw from here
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

    def _step_shaped(self, dt_s: float, h_now_m: float | None = None) -> float:
        """The streamed target (run on at its climb rate between messages) is the shaper's
        destination; the reference reaches it with limited acceleration and jerk, never
        faster than self.rate, and ff_gain of its velocity is the laws' climb feed-forward."""
        if self._ff_left_s > 0.0:
            self._ff_left_s -= dt_s
            self._stream += self._ff * dt_s  # the stream runs on between messages
        self.target = self._stream
        self.value, vel = self.shaper.step(self._stream, self.rate, dt_s, h_now_m)
        self.climb_rate = self.ff_gain * vel
        self.shaped = (vel, self.shaper.acc)
        if self._ff_left_s <= 0.0 and self.shaper.settled(self._stream):
            self.value, self.climb_rate = self._stream, 0.0
            self.shaper.start(self.value, 0.0)
            self._shaping = False
            self.shaped = None
        return self.value

    @property
    def arrived(self) -> bool:
        return self.value == self.target and self._ff_left_s <= 0.0 and not getattr(self, "_shaping", False)


class KinematicShaper:
    """A reference (position, velocity, acceleration) driven towards a target position with
    |acceleration| <= accel_max and |jerk| <= jerk_max, as ArduPilot's position controller
    shapes its targets (square-root controllers: position error -> velocity, velocity error
    -> acceleration, then the jerk limit). The velocity asked for is the fastest from which
    the reference still stops at the target, braking at `brake` times both limits (the margin
    the velocity loop needs), so a target that moves and then stops (a streamed ramp ending)
    is reached without overshoot: the reference trails a moving target by its stopping
    distance. The target's own velocity is not added: that would leave no room to stop."""

    def __init__(
        self,
        accel_max: float,
        jerk_max: float,
        kp: float = 1.0,
        kv: float = 2.0,
        brake: float = 0.5,
        leash_m: float = math.inf,
    ) -> None:
        self.accel_max, self.jerk_max, self.kp, self.kv, self.brake = accel_max, jerk_max, kp, kv, brake
        self.leash_m = leash_m
        self.pos = self.vel = self.acc = 0.0

    def start(self, pos: float, vel: float) -> None:
        self.pos, self.vel, self.acc = pos, vel, 0.0

    def stop_speed(self, dist_m: float) -> float:
        """The fastest speed from which the reference stops within dist_m, braking at the
        reduced limits (a, j): d = v^2/(2a) + v a/(2j); never more than kp * dist_m."""
        a, j = self.brake * self.accel_max, self.brake * self.jerk_max
        c = a / (2.0 * j)
        d = abs(dist_m)
        return min(self.kp * d, a * (math.sqrt(c * c + 2.0 * d / a) - c))

    def step(self, p_t: float, v_max: float, dt: float, follower_pos: float | None = None) -> tuple[float, float]:
        """Advance by dt towards p_t, never faster than v_max; follower_pos (the vehicle)
        keeps the reference within leash_m of it. Returns (position, velocity)."""
        e = p_t - self.pos
        v_des = math.copysign(min(v_max, self.stop_speed(e)), e)
        ev = v_des - self.vel
        a_des = math.copysign(min(self.kv * abs(ev), math.sqrt(2.0 * self.brake * self.jerk_max * abs(ev))), ev)
        a_des = max(-self.accel_max, min(self.accel_max, a_des))
        dj = self.jerk_max * dt
        self.acc += max(-dj, min(dj, a_des - self.acc))
        self.vel += self.acc * dt
        self.pos += self.vel * dt
        if follower_pos is not None and abs(self.pos - follower_pos) > self.leash_m:
            self.pos = follower_pos + math.copysign(self.leash_m, self.pos - follower_pos)
        return self.pos, self.vel

    def settled(self, p_t: float) -> bool:
        return abs(p_t - self.pos) < 1e-3 and abs(self.vel) < 1e-3 and abs(self.acc) < 1e-3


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
    if item.has_position and item.command in (mi.NAV_WAYPOINT, mi.NAV_LAND, mi.NAV_LOITER_TIME, mi.NAV_LOITER_UNLIM):
        along = track.along_cross(item.lat_deg, item.lon_deg)[0]
    alt = None
    if item.command in (mi.NAV_WAYPOINT, mi.NAV_TAKEOFF, mi.NAV_LOITER_TIME, mi.NAV_LOITER_UNLIM) and not (
        item.command != mi.NAV_TAKEOFF and not item.has_position and item.alt_m == 0.0
    ):
        alt = item_alt_above_home(item, home_alt_msl_m)
    return TrackItem(item.seq, item.command, along, alt, item.param1, item.param2)
