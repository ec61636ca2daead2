"""DoraEstimator.update (the one or two HeadingFrameObservers of a step) compiled by numba:
the same expressions in the same order, the products by np.dot (which numba hands to the same
OpenBLAS kernels numpy's @ uses), in one call instead of about thirty. `use_compiled(stack)`
checks it bit for bit against the Python update on random cases before the stack's
estimators use it, so a swap in mid-flight leaves the trajectory as it was. Imports numba:
load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import copy
import math
import random
import sys

import numpy as np
from numba import njit

from autopilot import frames

_wrap = njit(cache=True)(frames.wrap_pi)


@njit(cache=True)
def _observe(Ad, L, bu, pos0, pos1, psi, nu, dist, y, psi_ref):
    """HeadingFrameObserver.update's arithmetic; returns (xn, pos0, pos1, psi)."""
    c, s = math.cos(psi), math.sin(psi)
    dx, dy = y[0] - pos0, y[1] - pos1
    m = L.shape[1]
    innov = np.empty(m)
    innov[0] = c * dx + s * dy
    innov[1] = -s * dx + c * dy
    innov[2] = _wrap(y[2] - psi)
    if m == 6:
        innov[3] = y[3] - nu[0]
        innov[4] = y[4] - nu[1]
        innov[5] = y[5] - nu[2]
    xl = np.zeros(Ad.shape[0])
    xl[2] = _wrap(psi - psi_ref)
    xl[3:6] = nu
    xl[6:] = dist
    xn = np.dot(Ad, xl) + bu + np.dot(L, innov)
    x0, x1, x2 = xn[0], xn[1], xn[2]
    return xn, pos0 + c * x0 - s * x1, pos1 + s * x0 + c * x1, _wrap(psi_ref + x2)


@njit(cache=True)
def step(Ad, Bd, L1, L2, two, u, y, p1, nu1, dist1, p2, nu2, dist2, psi_ref):
    """Both observers of one DoraEstimator.update: y = (x, y, psi), p = (x, y, psi) of each
    observer, u the two thrusts; the second (if `two`) sees observer 1's (u, v, r) from before
    its step. Returns (xn1, pos and psi 1, xn2, pos and psi 2)."""
    bu = np.dot(Bd, u)
    y6 = np.empty(6)
    y6[:3] = y
    y6[3:] = nu1
    a, a0, a1, apsi = _observe(Ad, L1, bu, p1[0], p1[1], p1[2], nu1, dist1, y, psi_ref)
    if not two:
        return a, (a0, a1, apsi), a, (a0, a1, apsi)
    b, b0, b1, bpsi = _observe(Ad, L2, bu, p2[0], p2[1], p2[2], nu2, dist2, y6, psi_ref)
    return a, (a0, a1, apsi), b, (b0, b1, bpsi)


def fast_update(est, y, u, psi_ref: float) -> None:
    """What DoraEstimator.update does on a step with finite samples and both observers
    initialised (the caller checks)."""
    f, s = est.first, est.second
    two = s is not None
    o = s if two else f
    a, pa, b, pb = step(
        f.Ad,
        f.Bd,
        f.L,
        o.L,
        two,
        np.array(u, dtype=float),
        np.array(y),
        (f.pos[0], f.pos[1], f.psi),
        f.nu,
        f.dist,
        (o.pos[0], o.pos[1], o.psi),
        o.nu,
        o.dist,
        psi_ref,
    )
    f.pos, f.psi, f.nu, f.dist = [pa[0], pa[1]], pa[2], a[3:6], a[6:]
    if two:
        s.pos, s.psi, s.nu, s.dist = [pb[0], pb[1]], pb[2], b[3:6], b[6:]


def _fields(est) -> list:
    return [(o.pos, o.psi, o.nu.tolist(), o.dist.tolist()) for o in (est.first, est.second) if o is not None]


def _copy(est, states):
    """A copy of est whose observers start from `states` (pos, psi, nu, dist per observer),
    sharing est's gain matrices as they are (their layouts decide the bits)."""
    c = copy.copy(est)
    c.fast = None
    c.first, c.second = (copy.copy(o) if o is not None else None for o in (est.first, est.second))
    for o, (pos, psi, nu, dist) in zip((c.first, c.second), states):
        if o is not None:
            o.reset(pos[0], pos[1], psi)
            o.nu, o.dist = np.array(nu), np.array(dist)
    return c


def agrees(est, n: int = 200, seed: int = 1) -> bool:
    """True if fast_update gives the Python update's observer states bit for bit on n random
    steps of est's observers (its gains), each from a random state and sample."""
    rng = random.Random(seed)
    n_dist = len(est.first.dist)
    for _ in range(n):
        states = [
            (
                (rng.uniform(-300, 300), rng.uniform(-300, 300)),
                rng.uniform(-7, 7),
                (rng.uniform(-3, 3), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)),
                tuple(rng.uniform(-0.5, 0.5) for _ in range(n_dist)),
            )
            for _ in range(2)
        ]
        slow, fast = _copy(est, states), _copy(est, states)
        f = slow.first
        y = (f.pos[0] + rng.gauss(0, 3), f.pos[1] + rng.gauss(0, 3), rng.uniform(-4, 4))
        u, psi_ref = (rng.uniform(-30, 30), rng.uniform(-30, 30)), rng.uniform(-4, 4)
        slow.update(y[:2], y[2], u, psi_ref)
        fast_update(fast, y, u, psi_ref)
        if _fields(slow) != _fields(fast):
            return False
    return True


def checked(est, n: int = 200):
    """fast_update if it agrees with est's Python update (its gains, their layouts), else
    None and a warning."""
    if agrees(est, n):
        return fast_update
    print("warning: the compiled DORA observers differ from the Python ones; not used", file=sys.stderr)
    return None


def use_compiled(stack) -> bool:
    """Let the DORA stack's estimator step through fast_update, and each one a redesign
    builds once it is checked in turn (stack.check_observer). True if in use."""
    est = stack.estr
    fast = checked(est)
    if fast is None:
        return False
    stack.check_observer = lambda e: checked(e, 50)
    est.fast = fast  # a redesign since `est` was read checks its own
    return True
