"""Geometry the mission commands fly (pure, NE or NED metres, radians):

- `SplineLeg`: NAV_SPLINE_WAYPOINT. A cubic Hermite segment from origin to destination whose
  end tangents follow ArduCopter's AC_WPNav rules: the tangent at a waypoint between two spline
  legs is parallel to the line from the previous waypoint to the next one; next to a straight
  leg it is parallel to that leg; at a stop it is zero. As in AC_WPNav's SplineCurve, the two
  tangents together are limited to 4 chord lengths so that the curve cannot loop. Consecutive
  legs therefore share position and tangent direction at the waypoint (a C1 path through
  the points, not a polyline). Sampled by arc length.
- `PathTracker`: moves a target along a leg at a speed, limited in acceleration, in lateral
  acceleration on curves, and so that it can stop (or slow to the next leg's speed) at the end.
- `LoiterCircle`: NAV_LOITER_TURNS, as AC_Circle: starts at the point of the circle nearest
  the vehicle, angular rate min(CIRCLE_RATE, speed/r, sqrt(accel/r)) reached with a ramp,
  clockwise for a positive radius, nose towards the centre, done after `turns` full turns.
- `bearing` (ROI yaw), `YawSlew` (CONDITION_YAW), `seconds_until_utc` (NAV_DELAY).
"""

from __future__ import annotations

import math
from bisect import bisect_left
from collections.abc import Sequence
from dataclasses import dataclass

from autopilot.frames import wrap_pi

Vec = tuple[float, float, float]
TANGENT_CHORD_LIMIT = 4.0  # |v0| + |v1| <= 4 x chord (AC_WPNav SplineCurve keeps the same bound)
SAMPLES = 64


def _sub(a: Sequence[float], b: Sequence[float]) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _norm(a: Sequence[float]) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _scale(a: Sequence[float], k: float) -> Vec:
    return (a[0] * k, a[1] * k, a[2] * k)


def spline_tangents(
    prev: Vec | None,
    origin: Vec,
    dest: Vec,
    nxt: Vec | None,
    prev_is_spline: bool,
    next_is_spline: bool,
    prev_dest_tangent: Vec | None = None,
) -> tuple[Vec, Vec]:
    """End tangents of the spline leg origin -> dest, by AC_WPNav's rules. `prev` is None when
    the vehicle starts the leg stopped, `nxt` None when it stops at `dest`."""
    if prev is None:
        v0: Vec = (0.0, 0.0, 0.0)
    elif prev_is_spline and prev_dest_tangent is not None:
        v0 = prev_dest_tangent
    else:
        v0 = _sub(origin, prev)
    if nxt is None:
        v1: Vec = (0.0, 0.0, 0.0)
    elif next_is_spline:
        v1 = _sub(nxt, origin)
    else:
        v1 = _sub(nxt, dest)
    return v0, v1


class SplineLeg:
    """p(t) = h00 p0 + h10 v0 + h01 p1 + h11 v1, t in [0, 1]."""

    def __init__(
        self, origin: Sequence[float], dest: Sequence[float], v0: Sequence[float], v1: Sequence[float]
    ) -> None:
        self.p0: Vec = tuple(origin)
        self.p1: Vec = tuple(dest)
        chord = _norm(_sub(dest, origin))
        total = _norm(v0) + _norm(v1)
        k = 1.0
        if total > TANGENT_CHORD_LIMIT * chord and total > 0:
            k = TANGENT_CHORD_LIMIT * chord / total
        self.v0: Vec = _scale(v0, k)
        self.v1: Vec = _scale(v1, k)
        # arc-length table
        self._t = [i / SAMPLES for i in range(SAMPLES + 1)]
        self._s = [0.0]
        last = self.p0
        for t in self._t[1:]:
            p = self.position_t(t)
            self._s.append(self._s[-1] + _norm(_sub(p, last)))
            last = p
        self.length = self._s[-1]

    @property
    def dest_tangent(self) -> Vec:
        return self.v1

    def position_t(self, t: float) -> Vec:
        t2, t3 = t * t, t * t * t
        h00, h10, h01, h11 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2
        return tuple(h00 * a + h10 * b + h01 * c + h11 * d for a, b, c, d in zip(self.p0, self.v0, self.p1, self.v1))

    def derivative_t(self, t: float) -> Vec:
        t2 = t * t
        d00, d10, d01, d11 = 6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t
        return tuple(d00 * a + d10 * b + d01 * c + d11 * d for a, b, c, d in zip(self.p0, self.v0, self.p1, self.v1))

    def second_derivative_t(self, t: float) -> Vec:
        d00, d10, d01, d11 = 12 * t - 6, 6 * t - 4, -12 * t + 6, 6 * t - 2
        return tuple(d00 * a + d10 * b + d01 * c + d11 * d for a, b, c, d in zip(self.p0, self.v0, self.p1, self.v1))

    def t_at(self, s: float) -> float:
        if s <= 0.0 or self.length == 0.0:
            return 0.0
        if s >= self.length:
            return 1.0
        i = bisect_left(self._s, s)
        s0, s1 = self._s[i - 1], self._s[i]
        f = (s - s0) / (s1 - s0) if s1 > s0 else 0.0
        return self._t[i - 1] + f * (self._t[i] - self._t[i - 1])

    def sample(self, s: float) -> tuple[Vec, Vec, float]:
        """(position, unit tangent, curvature 1/m) at arc length s."""
        t = self.t_at(s)
        d = self.derivative_t(t)
        n = _norm(d)
        if n < 1e-9:  # a stopped end: use the chord direction
            d = _sub(self.p1, self.p0)
            n = _norm(d) or 1.0
            return self.position_t(t), _scale(d, 1.0 / n), 0.0
        dd = self.second_derivative_t(t)
        cx = (d[1] * dd[2] - d[2] * dd[1], d[2] * dd[0] - d[0] * dd[2], d[0] * dd[1] - d[1] * dd[0])
        return self.position_t(t), _scale(d, 1.0 / n), _norm(cx) / n**3


class StraightLeg:
    """A straight leg with the same interface as SplineLeg."""

    def __init__(self, origin: Sequence[float], dest: Sequence[float]) -> None:
        self.p0: Vec = tuple(origin)
        self.p1: Vec = tuple(dest)
        self.length = _norm(_sub(dest, origin))

    @property
    def dest_tangent(self) -> Vec:
        return _sub(self.p1, self.p0)

    def sample(self, s: float) -> tuple[Vec, Vec, float]:
        L = self.length
        if L == 0.0:
            return self.p1, (1.0, 0.0, 0.0), 0.0
        f = max(0.0, min(1.0, s / L))
        u = _scale(_sub(self.p1, self.p0), 1.0 / L)
        return tuple(a + f * (b - a) for a, b in zip(self.p0, self.p1)), u, 0.0


@dataclass(frozen=True)
class TrackLimits:
    speed_mps: float
    accel_mps2: float
    lat_accel_mps2: float
    end_speed_mps: float = 0.0  # speed to arrive with (0 = stop; > 0 passing through)


class PathTracker:
    """Moves a target along `leg`; `step` returns (position, velocity) of the target."""

    def __init__(self, leg, limits: TrackLimits, start_speed_mps: float = 0.0) -> None:
        self.leg = leg
        self.lim = limits
        self.s = 0.0
        self.v = max(0.0, start_speed_mps)

    @property
    def done(self) -> bool:
        return self.s >= self.leg.length - 1e-6

    def _curve_speed(self, s: float) -> float:
        lim = self.lim
        v = lim.speed_mps
        for ahead in (0.0, 0.5 * v, v):  # look a little ahead for the tightest curvature
            _p, _u, k = self.leg.sample(min(self.leg.length, s + ahead))
            if k > 1e-6:
                v = min(v, math.sqrt(lim.lat_accel_mps2 / k))
        return v

    def step(self, dt_s: float) -> tuple[Vec, Vec]:
        lim = self.lim
        remaining = max(0.0, self.leg.length - self.s)
        v_stop = math.sqrt(lim.end_speed_mps**2 + 2.0 * lim.accel_mps2 * remaining)
        v_target = min(self._curve_speed(self.s), v_stop)
        if self.v < v_target:
            self.v = min(v_target, self.v + lim.accel_mps2 * dt_s)
        else:
            self.v = max(v_target, self.v - 2.0 * lim.accel_mps2 * dt_s)
        self.s = min(self.leg.length, self.s + self.v * dt_s)
        p, u, _k = self.leg.sample(self.s)
        v = self.v if not self.done else lim.end_speed_mps
        return p, _scale(u, v)


class LoiterCircle:
    """A circle of `radius_m` round `center_ne`; `step` gives (target NE, velocity NE, yaw)."""

    def __init__(
        self,
        center_ne: Sequence[float],
        radius_m: float,
        turns: float,
        ccw: bool,
        vehicle_ne: Sequence[float],
        rate_max_rads: float,
        speed_max_mps: float,
        accel_max_mps2: float,
    ) -> None:
        self.center = (float(center_ne[0]), float(center_ne[1]))
        self.radius = max(0.0, float(radius_m))
        self.turns = turns
        self.dir = -1.0 if ccw else 1.0  # +1 clockwise seen from above (N->E)
        dn, de = vehicle_ne[0] - self.center[0], vehicle_ne[1] - self.center[1]
        self.angle = math.atan2(de, dn) if math.hypot(dn, de) > 1e-3 else 0.0
        self.angle_total = 0.0
        r = max(self.radius, 1e-3)
        self.omega_max = min(rate_max_rads, speed_max_mps / r, math.sqrt(accel_max_mps2 / r))
        self.ang_accel = min(accel_max_mps2 / r, self.omega_max)  # reach full rate in >= 1 s
        self.omega = 0.0

    def start_point(self) -> tuple[float, float]:
        return (
            self.center[0] + self.radius * math.cos(self.angle),
            self.center[1] + self.radius * math.sin(self.angle),
        )

    @property
    def done(self) -> bool:
        return self.angle_total >= self.turns * 2.0 * math.pi - 1e-9

    def step(self, dt_s: float) -> tuple[tuple[float, float], tuple[float, float], float]:
        if not self.done:
            self.omega = min(self.omega_max, self.omega + self.ang_accel * dt_s)
            d = min(self.omega * dt_s, self.turns * 2.0 * math.pi - self.angle_total)
            self.angle_total += d
            self.angle = wrap_pi(self.angle + self.dir * d)
        c, s = math.cos(self.angle), math.sin(self.angle)
        pos = (self.center[0] + self.radius * c, self.center[1] + self.radius * s)
        w = 0.0 if self.done else self.omega
        vel = (-self.dir * w * self.radius * s, self.dir * w * self.radius * c)
        return pos, vel, bearing(pos, self.center)


def bearing(from_ne: Sequence[float], to_ne: Sequence[float]) -> float:
    """Yaw (rad, 0 north, clockwise) that points from one point at another (ROI yaw)."""
    return math.atan2(to_ne[1] - from_ne[1], to_ne[0] - from_ne[0])


class YawSlew:
    """CONDITION_YAW as ArduCopter's auto_yaw fixed mode: a target heading reached at a rate,
    turning the way asked (direction 1 clockwise, -1 counter-clockwise, 0 the short way;
    relative turns with direction 0 go clockwise). `done` within 2 degrees, as verify_yaw."""

    TOLERANCE_RAD = math.radians(2.0)

    def __init__(
        self,
        current_yaw: float,
        angle_deg: float,
        rate_dps: float,
        direction: int,
        relative: bool,
        default_rate_dps: float,
    ) -> None:
        a = math.radians(angle_deg)
        if relative:
            direction = direction or 1
            self.turn = abs(a) * direction
        else:
            err = wrap_pi(a - current_yaw)
            if direction > 0 and err < 0:
                err += 2.0 * math.pi
            elif direction < 0 and err > 0:
                err -= 2.0 * math.pi
            self.turn = err
        self.start = current_yaw
        self.target = wrap_pi(current_yaw + self.turn)
        self.rate = math.radians(rate_dps if rate_dps > 0 else default_rate_dps)
        self.turned = 0.0

    def step(self, dt_s: float) -> float:
        """Commanded yaw after dt."""
        left = abs(self.turn) - self.turned
        self.turned += min(left, self.rate * dt_s)
        return wrap_pi(self.start + math.copysign(self.turned, self.turn))

    def reached(self, yaw: float) -> bool:
        return self.turned >= abs(self.turn) and abs(wrap_pi(yaw - self.target)) <= self.TOLERANCE_RAD


def seconds_until_utc(now_utc_s: float, hour: int, minute: int, second: int) -> float:
    """Seconds from `now_utc_s` (seconds since an epoch at midnight UTC) to the next
    hour:minute:second UTC; hour -1 means the next time minute:second comes round."""
    day = now_utc_s % 86400.0
    if hour < 0:
        hour_now = int(day // 3600)
        cand = hour_now * 3600 + minute * 60 + second
        wait = cand - day
        return wait if wait >= 0 else wait + 3600.0
    wait = hour * 3600 + minute * 60 + second - day
    return wait if wait >= 0 else wait + 86400.0
