"""Lateral control laws for the 747: pure objects, gains in, surface commands out.

- `StateFeedback`: the seed's u = -K x (pole placement or LQR) turned into a turn-rate
  follower: u = u_trim(r_ref) - K (x - x_trim(r_ref)), where (x_trim, u_trim) is the steady
  coordinated turn at yaw rate r_ref (design.turn_trim). r_ref = 0 is the seed's regulator.
  The state is either measured (full state) or the observer's estimate.
- `ReferenceModel`: optional (B7_REF_WN > 0, the default) turn entry: a bank-limited,
  rate-limited bank history made feasible for the model (design.roll_reference) replaces the
  step to the steady turn as (x_ref, u_ref); the seed's K only corrects the deviation from it.
- `Observer`: the seed's full-order Luenberger observer on y = [v, r], discretised (ZOH).
- `PidCascade`: the ArduPlane-style alternative: roll angle -> roll rate -> aileron (with
  feed-forward), and a yaw damper with sideslip feedback on the rudder.
Commands are clipped to the surface travel; angles in rad, rates in rad/s, v in m/s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from autopilot.control.pid import Pid, PidGains
from autopilot.vehicles.b747.design import RollReference, TurnTrim


class LateralState(NamedTuple):
    """[v, p, r, phi] as the controller sees it (measured or estimated); a named tuple (two
    or three are made every control tick, at a third of a frozen dataclass's cost)."""

    v_mps: float
    p_rads: float
    r_rads: float
    phi_rad: float

    def vector(self) -> np.ndarray:
        return np.array([self.v_mps, self.p_rads, self.r_rads, self.phi_rad])


def _clip2(u: np.ndarray, u_max: Sequence[float]) -> tuple[float, float]:
    u0, u1 = u.tolist()
    return (float(min(max(u0, -u_max[0]), u_max[0])), float(min(max(u1, -u_max[1]), u_max[1])))


class Observer:
    """xhat_{k+1} = F xhat_k + G [u_k; y_k] (design.discrete_observer). `y` = [v, r] measured,
    `u` = the surface commands actually sent (after clipping)."""

    def __init__(self, F: np.ndarray, G: np.ndarray) -> None:
        self.F = np.asarray(F, float)
        self.G = np.asarray(G, float)
        self.xhat = np.zeros(self.F.shape[0])

    def reset(self, xhat: Sequence[float] | None = None) -> None:
        self.xhat = np.zeros(self.F.shape[0]) if xhat is None else np.asarray(xhat, float).copy()

    def estimate(self) -> LateralState:
        return LateralState(*self.xhat.tolist())

    def update(self, u: Sequence[float], y: Sequence[float]) -> None:
        if not all(map(math.isfinite, (*u, *y))):
            return  # a bad sample is skipped; the estimate coasts on the model
        self.xhat = observer_step(self.F, self.G, self.xhat, u[0], u[1], y[0], y[1])


def observer_step(F, G, xhat, u0, u1, y0, y1):
    """F xhat + G [u0, u1, y0, y1] (numpy, or numba compiling this source: law_kernel.py)."""
    return F @ xhat + G @ np.array([u0, u1, y0, y1])


class ReferenceModel:
    """Turn entry for the state-feedback laws (B7_REF_WN > 0): the bank target phi_c =
    phi_per_r r_ref is followed by a critically damped second-order filter (natural frequency
    wn) whose roll rate and roll acceleration are limited; design.RollReference turns that
    bank history into the feasible [v = 0, p, r, phi] and the surfaces that fly it. Euler
    steps at the control rate (wn <= 1 rad/s, dt = 0.02 s)."""

    def __init__(self, ref: RollReference, trim: TurnTrim, wn: float, p_max: float, pdot_max: float, dt: float) -> None:
        self.ref, self.trim = ref, trim
        self.wn, self.p_max, self.pdot_max, self.dt = wn, p_max, pdot_max, dt
        self.phi = self.p = self.r = 0.0

    def reset(self, x: LateralState) -> None:
        self.phi, self.p, self.r = x.phi_rad, x.p_rads, x.r_rads

    def step(self, r_ref: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance one tick towards the turn at r_ref; returns (x_ref, u_ref)."""
        x, u, (self.phi, self.p, self.r) = self.advance(r_ref)
        return x, u

    def advance(self, r_ref: float):
        """reference_step from this model's state and constants."""
        ref = self.ref
        return reference_step(
            self.phi, self.p, self.r, r_ref, self.wn, self.trim.phi_per_r, self.pdot_max, self.p_max, self.dt,
            ref.u_coef, ref.r_coef,
        )  # fmt: skip


def reference_step(phi, p, r, r_ref, wn, phi_per_r, pdot_max, p_max, dt, u_coef, r_coef):
    """One Euler step of ReferenceModel from (phi, p, r): returns (x_ref, u_ref, the next
    (phi, p, r)). Numpy, or numba compiling this source (law_kernel.py)."""
    phi_c = phi_per_r * r_ref
    pdot = wn * wn * (phi_c - phi) - 2.0 * wn * p
    pdot = min(max(pdot, -pdot_max), pdot_max)
    if abs(p) >= p_max and pdot * p > 0.0:
        pdot = 0.0
    s = np.array([p, r, phi, pdot])
    u = u_coef @ s
    x = np.array([0.0, p, r, phi])
    rdot = float(r_coef @ s)
    return x, u, (phi + p * dt, min(max(p + pdot * dt, -p_max), p_max), r + rdot * dt)


class StateFeedback:
    """Turn-rate follower around the seed's state feedback (see module docstring). With a
    ReferenceModel, x_ref and u_ref come from it instead of the steady turn at r_ref."""

    def __init__(
        self, K: np.ndarray, trim: TurnTrim, u_max: Sequence[float], reference: ReferenceModel | None = None
    ) -> None:
        self.K = np.asarray(K, float)
        self.trim = trim
        self.u_max = tuple(u_max)
        self.reference = reference

    def update(self, x: LateralState, r_ref: float) -> tuple[float, float]:
        if self.reference is not None:
            x_ref, u_ref = self.reference.step(r_ref)
        else:
            x_ref, u_ref = r_ref * self.trim.x_per_r, r_ref * self.trim.u_per_r
        return feedback(self.K, x.vector(), x_ref, u_ref, self.u_max)


def feedback(K, x, x_ref, u_ref, u_max):
    """u_ref - K (x - x_ref) clipped to +-u_max (numpy, or numba compiling this source)."""
    u0, u1 = u_ref - K @ (x - x_ref)
    return (float(min(max(u0, -u_max[0]), u_max[0])), float(min(max(u1, -u_max[1]), u_max[1])))


@dataclass(frozen=True)
class CascadeGains:
    roll_tconst_s: float  # roll angle error -> rate target time constant (RLL2SRV_TCONST)
    roll_rate_max: float  # rad/s
    rate: PidGains  # roll-rate PID on p, output aileron rad (FF on the rate target)
    yaw: PidGains  # yaw-rate PID on r, output rudder rad (sign handled here)
    slip_gain: float  # rudder rad per m/s of lateral velocity


class PidCascade:
    """ArduPlane-like roll and yaw loops. Aileron: p_tgt = clip((phi_ref - phi) / TCONST),
    da = FF p_tgt + PID(p_tgt - p). Rudder: dr = -PID(r_ref - r) - slip_gain v (a positive
    rudder yaws the 747 left here: B(3,2) < 0, and pushes v positive: B(1,2) > 0)."""

    def __init__(self, gains: CascadeGains, u_max: Sequence[float]) -> None:
        self.gains = gains
        self.u_max = tuple(u_max)
        self.rate_pid = Pid(gains.rate)
        self.yaw_pid = Pid(gains.yaw)
        self._sat = (False, False)

    def set_gains(self, gains: CascadeGains) -> None:
        self.gains = gains
        self.rate_pid.set_gains(gains.rate)
        self.yaw_pid.set_gains(gains.yaw)

    def reset(self) -> None:
        self.rate_pid.reset()
        self.yaw_pid.reset()

    def update(self, x: LateralState, phi_ref: float, r_ref: float, dt: float) -> tuple[float, float]:
        g = self.gains
        p_tgt = (phi_ref - x.phi_rad) / g.roll_tconst_s
        p_tgt = min(max(p_tgt, -g.roll_rate_max), g.roll_rate_max)
        da = self.rate_pid.update(p_tgt, x.p_rads, dt, limit=self._sat[0]) + self.rate_pid.ff()
        dr = -self.yaw_pid.update(r_ref, x.r_rads, dt, limit=self._sat[1]) - g.slip_gain * x.v_mps
        out = _clip2(np.array([da, dr]), self.u_max)
        self._sat = (out[0] != da, out[1] != dr)
        return out
