"""Plant-agnostic trim and linearisation. Works on any `f(t, x, u) -> dx/dt` with named
states and inputs; returns `lti.LinearModel`s (`.to_statespace()` for python-control). No
plant is imported here, nor python-control or scipy.optimize at import (vehicles trim and
linearise before their first HEARTBEAT; a square trim needs no scipy.optimize at all)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from autopilot.control.lti import LinearModel

Deriv = Callable[[float, Sequence[float], Sequence[float]], Sequence[float]]

# Central differences with h_i = REL_STEP * max(1, |z_i|): the truncation error is O(h^2)
# (about 1e-12 relative here) and the round-off about eps/h ~ 1e-10, so 1e-6 keeps both far
# below the 1e-6 agreement the tests ask for.
REL_STEP = 1e-6


class TrimError(ValueError):
    """No equilibrium found: the message gives the residual and what was free."""


@dataclass(frozen=True)
class TrimResult:
    x: np.ndarray
    u: np.ndarray
    residual: float


def trim(
    f: Deriv,
    x0: Sequence[float],
    u0: Sequence[float],
    *,
    free_x: Sequence[int] = (),
    free_u: Sequence[int] = (),
    zero_derivs: Sequence[int] | None = None,
    bounds_u: tuple[Sequence[float], Sequence[float]] | None = None,
    tol: float = 1e-8,
) -> TrimResult:
    """Find x, u with the chosen derivatives zero, moving only the free states and inputs.

    zero_derivs defaults to every state. Raises TrimError if the best residual (max abs
    derivative) is above tol, for example when the plant cannot hold that condition.

    A square problem without bounds (as many free values as zeroed derivatives, as the
    airship's) is solved by Newton's method on the central-difference Jacobian, without
    scipy.optimize (0.15-0.5 s to import before a first HEARTBEAT); on the airship it lands
    within an ulp of least squares' root, with a smaller residual. Otherwise, or if Newton does
    not converge, scipy's least_squares."""
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    fx, fu = list(free_x), list(free_u)
    rows = list(range(len(x0))) if zero_derivs is None else list(zero_derivs)
    if not fx and not fu:
        raise TrimError("trim needs at least one free state or input")

    def unpack(z):
        x, u = x0.copy(), u0.copy()
        x[fx] = z[: len(fx)]
        u[fu] = z[len(fx) :]
        return x, u

    def resid(z):
        x, u = unpack(z)
        return np.asarray(f(0.0, x, u), dtype=float)[rows]

    z0 = np.concatenate([x0[fx], u0[fu]])
    lo = np.full(len(z0), -np.inf)
    hi = np.full(len(z0), np.inf)
    if bounds_u is not None:
        lo[len(fx) :] = np.asarray(bounds_u[0], dtype=float)[fu]
        hi[len(fx) :] = np.asarray(bounds_u[1], dtype=float)[fu]
    z0 = np.clip(z0, np.where(np.isfinite(lo), lo, z0), np.where(np.isfinite(hi), hi, z0))
    z = _newton(resid, z0) if bounds_u is None and len(rows) == len(z0) else None
    if z is None:
        from scipy.optimize import least_squares

        z = least_squares(resid, z0, bounds=(lo, hi), xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000).x
    x, u = unpack(z)
    r = float(np.max(np.abs(resid(z)))) if rows else 0.0
    if not np.isfinite(r) or r > tol:
        raise TrimError(
            f"no trim: residual {r:.3g} > {tol:g} with free states {fx} and free inputs {fu}"
            " (the condition may be outside what the actuators can hold)"
        )
    return TrimResult(x, u, r)


def _newton(resid, z0: np.ndarray, max_iter: int = 50) -> np.ndarray | None:
    """The root of a square resid(z) = 0 from z0, or None if Newton's steps do not settle
    (singular or non-finite Jacobian, no convergence). Stops when the residual is zero or a
    step is below 4 ulp of z."""
    z = z0.copy()
    for _ in range(max_iter):
        r = resid(z)
        if not np.all(np.isfinite(r)):
            return None
        if not np.any(r):
            return z
        J = _central_difference(resid, z, len(z), REL_STEP)
        try:
            dz = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(dz)):
            return None
        z = z + dz
        if np.max(np.abs(dz)) <= 4 * np.finfo(float).eps * max(1.0, float(np.max(np.abs(z)))):
            return z
    return None


def jacobians(
    f: Deriv, x: Sequence[float], u: Sequence[float], rel_step: float = REL_STEP
) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) = (df/dx, df/du) at (x, u) by central differences."""
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    A = _central_difference(lambda xi: f(0.0, xi, u), x, len(x), rel_step)
    B = _central_difference(lambda ui: f(0.0, x, ui), u, len(x), rel_step)
    return A, B


def linearize(
    f: Deriv,
    x: Sequence[float],
    u: Sequence[float],
    state_names: Sequence[str],
    input_names: Sequence[str],
    rel_step: float = REL_STEP,
    name: str = "linear",
) -> LinearModel:
    """The linear model (full-state output) of f about (x, u)."""
    A, B = jacobians(f, x, u, rel_step)
    return LinearModel.of(A, B, states=state_names, inputs=input_names, outputs=state_names, name=name)


def _central_difference(g, z: np.ndarray, rows: int, rel_step: float) -> np.ndarray:
    """d g / d z by central differences, one column per element of z (step rel_step * max(1, |z_i|))."""
    J = np.zeros((rows, len(z)))
    for i in range(len(z)):
        h = rel_step * max(1.0, abs(z[i]))
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        J[:, i] = (np.asarray(g(zp)) - np.asarray(g(zm))) / (2 * h)
    return J
