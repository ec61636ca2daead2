"""DORA control laws as pure objects (gains in, thrust out).

- `LqrLaw`: the seed's u = -K e (§3.2) on the estimate, e expressed in the frame of the
  reference heading (the design is at heading 0), thrust clipped to the motor limits.
- `PidCascade`: an ArduPilot-style cascade for CTRL_TYPE 0. Position P gives a surge-speed
  target along the heading and, when the target is off to the side, a heading target towards
  it; a speed PID gives the common thrust and a heading P plus yaw-rate PID the differential.
- `AltitudeHold`: T3 from the altimeter (height P -> climb-rate PI on an alpha-beta estimate).
Nothing here reads truth; `est` is (x, y, psi, u, v, r) from autopilot.vehicles.dora.estimation."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from autopilot.control.pid import Pid, PidGains
from autopilot.frames import wrap_pi


class Reference(NamedTuple):
    """Where to be: north, east (m from the origin), heading (rad), and the surge speed the
    target moves with along that heading (a waypoint leg's carrot; 0 for a hover). A named
    tuple: one is made every control step, at a third of a frozen dataclass's cost."""

    x_m: float
    y_m: float
    psi_rad: float
    u_ref_mps: float = 0.0


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def clamp3(t1: float, t2: float, t3: float, lo: float, hi: float, t3_max: float) -> tuple[float, float, float]:
    """(min(hi, max(lo, t1)), min(hi, max(lo, t2)), min(t3_max, max(-t3_max, t3))) with the
    builtins' choices spelt out (max(a, b) is b only if b > a; min(a, b) b only if b < a):
    the same results, NaN and signed zeros included, without six calls."""
    t1 = t1 if t1 > lo else lo
    t2 = t2 if t2 > lo else lo
    t3 = t3 if t3 > -t3_max else -t3_max
    return (t1 if t1 < hi else hi), (t2 if t2 < hi else hi), (t3 if t3 < t3_max else t3_max)


YAW_RESERVE = 0.3  # mix_surge_first's share of the range kept for the differential


def mix_surge_first(
    t1: float, t2: float, lo: float, hi: float, yaw_reserve: float = YAW_RESERVE
) -> tuple[float, float]:
    """Fit (T1, T2) into [lo, hi]: the common thrust may use (1 - yaw_reserve) of the range,
    the differential gets what is left. In a wind the weathercock moment outweighs what 1 m of
    thruster spacing can give, so spending the motors on yaw would leave nothing to hold
    position; the reserve keeps enough differential to steer on a leg (ArduCopter likewise
    keeps roll and pitch before yaw)."""
    if lo <= t1 <= hi and lo <= t2 <= hi:
        return t1, t2
    if not (math.isfinite(t1) and math.isfinite(t2)):
        return 0.0, 0.0
    # the clips and min() spelt out, so that numba compiles this source (observer_kernel.py)
    k = 1.0 - yaw_reserve
    mean, m_lo, m_hi = 0.5 * (t1 + t2), k * lo, k * hi
    mean = m_lo if mean < m_lo else m_hi if mean > m_hi else mean
    half = 0.5 * (t1 - t2)
    room = mean - lo if mean - lo < hi - mean else hi - mean  # min(hi - mean, mean - lo)
    half = -room if half < -room else room if half > room else half
    return mean + half, mean - half


def heading_frame_error(est: Sequence[float], ref: Reference) -> tuple[float, float, float]:
    """The position error of est from ref in the frame of the reference heading, and its length."""
    c, s = math.cos(ref.psi_rad), math.sin(ref.psi_rad)
    dx, dy = est[0] - ref.x_m, est[1] - ref.y_m
    ex, ey = c * dx + s * dy, -s * dx + c * dy
    return ex, ey, math.hypot(ex, ey)


class LqrLaw:
    """T = -K e with e = (R(-psi_ref)(p - p_ref), psi - psi_ref, u - u_ref, v, r); the position error is
    limited to `err_max_m` so a far target gives a bounded (saturated) push, not a huge one."""

    def __init__(
        self, K: np.ndarray, t_min_n: float, t_max_n: float, err_max_m: float = 8.0, B_ff: np.ndarray | None = None
    ) -> None:
        self.K = np.asarray(K, dtype=float)
        self.t_min, self.t_max = t_min_n, t_max_n
        self.err_max_m = err_max_m
        self.B_ff = B_ff  # (2, 3): thrust that cancels an estimated force, None = off
        self._neg_k = (None, None)

    def neg_k(self) -> np.ndarray:
        """-K, negated once per gain matrix."""
        if self._neg_k[0] is not self.K:
            self._neg_k = (self.K, -self.K)
        return self._neg_k[1]

    def error(self, est: Sequence[float], ref: Reference) -> np.ndarray:
        ex, ey, d = heading_frame_error(est, ref)
        if d > self.err_max_m:
            ex, ey = ex * self.err_max_m / d, ey * self.err_max_m / d
        return np.array([ex, ey, wrap_pi(est[2] - ref.psi_rad), est[3] - ref.u_ref_mps, est[4], est[5]])

    def update(self, est: Sequence[float], ref: Reference, dist: Sequence[float] | None = None) -> tuple[float, float]:
        """dist: estimated body accelerations (d_u, d_v, d_r); cancelled when B_ff is set."""
        t = self.neg_k() @ self.error(est, ref)
        if self.B_ff is not None and dist is not None and len(dist) == 3:
            t = t - self.B_ff @ np.asarray(dist, dtype=float)
        return mix_surge_first(float(t[0]), float(t[1]), self.t_min, self.t_max)


@dataclass(frozen=True)
class CascadeGains:
    pos_p: float = 0.3  # (m/s) per m of along-heading error
    speed_max_mps: float = 3.0
    speed: PidGains = PidGains(p=8.0, i=2.0, d=0.0, imax=12.0)  # N per m/s
    yaw_p: float = 1.0  # (rad/s) per rad
    yaw_rate_max_rads: float = 0.3
    yaw_rate: PidGains = PidGains(p=60.0, i=10.0, d=0.0, imax=8.0)  # N m per rad/s
    near_m: float = 15.0  # closer than this: hold the reference heading


class PidCascade:
    def __init__(self, g: CascadeGains, arm_m: float, t_min_n: float, t_max_n: float) -> None:
        self.g = g
        self.arm_m = arm_m
        self.t_min, self.t_max = t_min_n, t_max_n
        self.speed = Pid(g.speed)
        self.rate = Pid(g.yaw_rate)
        self.heading_target = 0.0
        self._sat = False

    def reset(self) -> None:
        self.speed.reset()
        self.rate.reset()

    def update(self, est: Sequence[float], ref: Reference, dt_s: float) -> tuple[float, float]:
        g = self.g
        dx, dy = ref.x_m - est[0], ref.y_m - est[1]
        dist = math.hypot(dx, dy)
        psi = est[2]
        if dist > g.near_m:
            self.heading_target = math.atan2(dy, dx)
        else:
            self.heading_target = ref.psi_rad
        along = dx * math.cos(psi) + dy * math.sin(psi)
        # slow down while the nose is far off the heading target
        align = max(0.0, math.cos(wrap_pi(self.heading_target - psi)))
        speed_t = _clip(g.pos_p * along, -g.speed_max_mps, g.speed_max_mps) * align
        t_sum = self.speed.update(speed_t, est[3], dt_s, limit=self._sat)
        rate_t = _clip(g.yaw_p * wrap_pi(self.heading_target - psi), -g.yaw_rate_max_rads, g.yaw_rate_max_rads)
        moment = self.rate.update(rate_t, est[5], dt_s, limit=self._sat)
        diff = moment / self.arm_m  # T1 - T2
        t1, t2 = 0.5 * (t_sum + diff), 0.5 * (t_sum - diff)
        c1, c2 = mix_surge_first(t1, t2, self.t_min, self.t_max)
        self._sat = (c1 != t1) or (c2 != t2)
        return c1, c2


class AltitudeHold:
    """T3 = PI on climb rate, climb-rate target = P on height, both on an alpha-beta estimate."""

    def __init__(
        self,
        t3_max_n: float,
        h_p: float = 0.5,
        climb_max_mps: float = 1.0,
        rate: PidGains = PidGains(p=20.0, i=2.0, d=0.0, imax=10.0),
        alpha: float = 0.2,
        beta: float = 0.02,
    ) -> None:
        self.t3_max = t3_max_n
        self.h_p, self.climb_max = h_p, climb_max_mps
        self.pid = Pid(rate)
        self.alpha, self.beta = alpha, beta
        self.h, self.w = 0.0, 0.0
        self.initialised = False

    def measure(self, h_meas: float, dt_s: float) -> None:
        """Alpha-beta update from one altimeter sample taken dt_s after the previous one."""
        if not math.isfinite(h_meas):
            return
        if not self.initialised:
            self.h, self.w, self.initialised = h_meas, 0.0, True
            return
        hp = self.h + self.w * dt_s
        r = h_meas - hp
        self.h = hp + self.alpha * r
        self.w = self.w + self.beta * r / dt_s

    def update(self, h_target: float, dt_s: float, climb_target: float | None = None) -> float:
        if climb_target is None:
            climb_target = _clip(self.h_p * (h_target - self.h), -self.climb_max, self.climb_max)
        t3 = self.pid.update(climb_target, self.w, dt_s)
        return _clip(t3, -self.t3_max, self.t3_max)


class Weathervane:
    """Lets the hover heading follow the nose into the wind: the reference heading moves
    towards the heading estimate with time constant tau_s (0 = hold the commanded heading).
    DORA has no side thruster, so in a crosswind it can hold position or heading, not both; the
    linear model is about a wind on the nose, so the reference should be where the wind comes
    from. The same idea as ArduPlane's Q_WVANE_GAIN for VTOL hover."""

    def __init__(self, tau_s: float) -> None:
        self.tau_s = tau_s
        self.psi_ref = 0.0

    def reset(self, psi_rad: float) -> None:
        self.psi_ref = psi_rad

    def update(self, psi_est: float, dt_s: float) -> float:
        if self.tau_s > 0.0:
            self.psi_ref = wrap_pi(self.psi_ref + dt_s / self.tau_s * wrap_pi(psi_est - self.psi_ref))
        return self.psi_ref
