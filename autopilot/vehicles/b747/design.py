"""Gain design for the lateral model x = [v, p, r, phi], u = [da, dr] (seed 003 §5).

Sign conventions are the seed's: u = -K x (so A - B K is the closed loop) and the observer
xhat' = A xhat + B u + L (y - C xhat) (error dynamics A - L C). Pole placement uses
python-control's `place` (scipy's Yang-Tits algorithm): multi-input placement is not unique,
so our K places the seed's poles exactly but differs from the seed's Scilab `ppol` gain
(Eq.44); LQR is unique and reproduces Eq.49 and Eq.53. Both go through autopilot.control.lti
(python-control's numerics without importing it; place imports scipy.signal when used)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from autopilot.control import lti

C_VR = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])  # y = [v, r], seed Eq.20


class DesignError(ValueError):
    """A gain design was refused; the message says why."""


def handling_poles(roll: float, dutch_wn: float, dutch_zeta: float, spiral: float) -> list[complex]:
    """The four closed-loop poles from a roll root, a Dutch-roll natural frequency and damping
    and a spiral root (seed §5.2: -0.8, 0.5 rad/s, 0.7, -0.0346)."""
    if not (roll < 0 and spiral < 0 and dutch_wn > 0 and 0 < dutch_zeta < 1):
        raise DesignError("poles need roll < 0, spiral < 0, wn > 0 and 0 < zeta < 1")
    re = -dutch_zeta * dutch_wn
    im = dutch_wn * math.sqrt(1.0 - dutch_zeta**2)
    return [complex(roll), complex(re, im), complex(re, -im), complex(spiral)]


def _checked(M: np.ndarray, what: str) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if not np.all(np.isfinite(M)):
        raise DesignError(f"{what} is not finite")
    return M


# Seed 003 Eq.44 (L571), the Scilab `ppol` gain printed for the seed's poles (roll -0.8, Dutch
# roll wn 0.5 zeta 0.7, spiral -0.0346); columns [v, p, r, phi], rows [da, dr]. The same numbers
# as plants/b747/seed.SEED_K_PP (a unit test holds them equal; the core reads no plants).
SEED_EQ44_K_PP = ((0.4801967, 7.1693373, 3.8188348, 0.4540873), (2.73062155, 1.1818542, 7.8766759, 1.339517))


def place_gain(A, B, poles: Sequence[complex]) -> np.ndarray:
    """K with eig(A - B K) = poles (python-control `place`)."""
    try:
        K = lti.place(np.asarray(A, float), np.asarray(B, float), list(poles))
    except Exception as exc:  # scipy raises ValueError / LinAlgError for bad requests
        raise DesignError(f"pole placement failed: {exc}") from None
    return _checked(K, "pole-placement gain")


def lqr_gain(A, B, Q, R) -> np.ndarray:
    """Continuous LQR gain K = R^-1 B' P (python-control `lqr`), seed Eq.45-49."""
    try:
        K, _S, _E = lti.lqr(np.asarray(A, float), np.asarray(B, float), np.asarray(Q, float), np.asarray(R, float))
    except Exception as exc:
        raise DesignError(f"LQR design failed: {exc}") from None
    return _checked(K, "LQR gain")


def observer_place_gain(A, C, poles: Sequence[complex]) -> np.ndarray:
    """L with eig(A - L C) = poles, by duality (seed §5.5)."""
    return place_gain(np.asarray(A, float).T, np.asarray(C, float).T, poles).T


def observer_lqr_gain(A, C, Qo, Ro) -> np.ndarray:
    """LQR-dual (steady-state Kalman-like) observer gain L = P C' Ro^-1 (seed §5.6, Eq.51-53)."""
    return lqr_gain(np.asarray(A, float).T, np.asarray(C, float).T, Qo, Ro).T


@dataclass(frozen=True)
class TurnTrim:
    """The family of steady coordinated turns: for a yaw rate r the equilibrium is
    x = r * x_per_r (v = 0, p = 0) with u = r * u_per_r."""

    x_per_r: np.ndarray  # (4,)
    u_per_r: np.ndarray  # (2,)

    @cached_property
    def phi_per_r(self) -> float:
        return float(self.x_per_r[3])


def turn_trim(A, B) -> TurnTrim:
    """Solve rows 1-3 of A x + B u = 0 with v = p = 0 and r = 1 for phi, da and dr (row 4,
    phidot = p, holds by itself). Zero sideslip is the choice that fixes the one free
    direction of the equilibrium set."""
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    M = np.column_stack([A[:3, 3], B[:3, 0], B[:3, 1]])
    rhs = -A[:3, 2]
    try:
        phi, da, dr = np.linalg.solve(M, rhs)
    except np.linalg.LinAlgError:
        raise DesignError("no coordinated-turn trim: [A(:,phi) B] is singular") from None
    return TurnTrim(np.array([0.0, 0.0, 1.0, phi]), np.array([da, dr]))


def discrete_observer(A, B, C, L, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of xhat' = (A - L C) xhat + [B L] [u; y]: returns
    (F, G) with xhat_{k+1} = F xhat_k + G [u_k; y_k] (exact for inputs held over dt)."""
    A, B, C, L = (np.asarray(M, float) for M in (A, B, C, L))
    return lti.c2d_zoh(A - L @ C, np.hstack([B, L]), dt)


@dataclass(frozen=True)
class RollReference:
    """A dynamically feasible turn entry for the linear model (v = 0 throughout): pick a bank
    history phi(t) (with p = phi', p' = phi''), then rows 1-2 of x' = A x + B u give the two
    surfaces and row 3 the yaw rate, r' = r_coef . [p, r, phi, p'] (the zero dynamics; stable
    when r_coef[1] < 0). u = u_coef @ [p, r, phi, p']. Its steady state is the turn trim."""

    u_coef: np.ndarray  # (2, 4)
    r_coef: np.ndarray  # (4,)


def roll_reference(A, B) -> RollReference:
    """Solve rows 1-2 for (da, dr) given v = 0 and (p, r, phi, p'); refuse if the 2x2 input
    block is singular or the yaw-rate zero dynamics are unstable (a reference could diverge)."""
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    Bi = B[:2, :]
    if abs(np.linalg.det(Bi)) < 1e-12:
        raise DesignError("no roll reference: rows 1-2 of B are singular")
    Binv = np.linalg.inv(Bi)
    # [v', p'] = A[:2, 1:] [p, r, phi] + Bi u with v' = 0
    rhs = np.zeros((2, 4))
    rhs[:, 0:3] = -A[:2, 1:4]
    rhs[1, 3] = 1.0
    u_coef = Binv @ rhs
    r_coef = np.zeros(4)
    r_coef[0:3] = A[2, 1:4]
    r_coef += B[2, :] @ u_coef
    if r_coef[1] >= 0.0:
        raise DesignError(f"no roll reference: yaw-rate zero dynamics unstable ({r_coef[1]:.4f} 1/s)")
    return RollReference(u_coef, r_coef)
