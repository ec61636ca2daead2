"""DoraEstimator.update (the one or two HeadingFrameObservers of a step) compiled by numba:
the same expressions in the same order, the products by np.dot (which numba hands to the same
OpenBLAS kernels numpy's @ uses), in one call instead of about thirty; and DoraStack.update's
LQR branch (LqrLaw.update, the motor clip) fused with that step into one call (`fast_lqr`),
the error's length from Python's math.hypot (numba's hypot differs in the last bit on a few
inputs). `use_compiled(stack)` checks both bit for bit against the Python code on random
cases before the stack uses them, so a swap in mid-flight leaves the trajectory as it was.
Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import copy
import math
import random
import sys
from types import SimpleNamespace

import numpy as np
from numba import njit

from autopilot import frames
from autopilot.vehicles.dora import laws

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
def _steps(Ad, Bd, L1, L2, two, u0, u1, y0, y1, y2, f0, f1, fpsi, nu1, dist1, o0, o1, opsi, nu2, dist2, psi_ref, out):
    """Both observers of one DoraEstimator.update: y = the measured (x, y, psi), (f0, f1, fpsi)
    and (o0, o1, opsi) the first and second observer's position and heading, (u0, u1) the two
    thrusts; the second (if `two`) sees observer 1's (u, v, r) from before its step. The new
    (u, v, r) and forces are written into nu and dist in place, the new positions and
    headings into out[0:6] (first, then second)."""
    u = np.empty(2)
    u[0], u[1] = u0, u1
    bu = np.dot(Bd, u)
    y6 = np.empty(6)
    y6[0], y6[1], y6[2] = y0, y1, y2
    y6[3:] = nu1
    a, out[0], out[1], out[2] = _observe(Ad, L1, bu, f0, f1, fpsi, nu1, dist1, y6[:3], psi_ref)
    if two:
        b, out[3], out[4], out[5] = _observe(Ad, L2, bu, o0, o1, opsi, nu2, dist2, y6, psi_ref)
        nu2[:] = b[3:6]
        dist2[:] = b[6:]
    nu1[:] = a[3:6]
    dist1[:] = a[6:]


@njit(cache=True)
def _pmin(a, b):
    """Python's min(a, b): a unless b is smaller."""
    return b if b < a else a


@njit(cache=True)
def _pmax(a, b):
    return b if b > a else a


_mix = njit(cache=True)(laws.mix_surge_first)


@njit(cache=True)
def _lqr_steps(
    neg_k, b_ff, ff, err_max, t_min, t_max, reserve, Ad, Bd, L1, L2, two,
    ex, ey, d, u_ref, y0, y1, y2, f0, f1, fpsi, nu1, dist1, o0, o1, opsi, nu2, dist2, psi_ref, out,
):  # fmt: skip
    """LqrLaw.update on the estimate (observer 2's, or 1's alone), given its heading-frame
    position error (ex, ey) and its Python math.hypot d, the thrusts clipped to the motor
    limits as DoraStack.update does (into out[6:8]), then _steps with them."""
    if d > err_max:
        ex, ey = ex * err_max / d, ey * err_max / d
    e = np.empty(6)
    e[0], e[1], e[2] = ex, ey, _wrap(opsi - psi_ref)
    e[3], e[4], e[5] = nu2[0] - u_ref, nu2[1], nu2[2]
    t = np.dot(neg_k, e)
    if ff:
        t = t - np.dot(b_ff, dist2)
    t1, t2 = _mix(t[0], t[1], t_min, t_max, reserve)
    t1 = _pmin(t_max, _pmax(t_min, t1))
    t2 = _pmin(t_max, _pmax(t_min, t2))
    out[6], out[7] = t1, t2
    _steps(Ad, Bd, L1, L2, two, t1, t2, y0, y1, y2, f0, f1, fpsi, nu1, dist1, o0, o1, opsi, nu2, dist2, psi_ref, out)


def _constants(est, law) -> tuple:
    """_lqr_steps' arguments that stay for one estimator and law (matrices, limits)."""
    f, s = est.first, est.second
    o = s or f
    ff = law.B_ff is not None and len(o.dist) == 3
    b_ff = law.B_ff if ff else _NO_FF
    return (
        law.neg_k(),
        b_ff,
        ff,
        law.err_max_m,
        law.t_min,
        law.t_max,
        laws.YAW_RESERVE,
        f.Ad,
        f.Bd,
        f.L,
        o.L,
        s is not None,
    )


def fast_lqr(stack, e) -> tuple[float, float] | None:
    """DoraStack.update's LQR branch and its estimator step in one compiled call: the thrusts
    (t1, t2), clipped, with stack.estr stepped on them; None (nothing done) where the compiled
    observer step does not apply (DoraEstimator.update's conditions). e: stack.estr.state()
    before the step."""
    est, law, ref = stack.estr, stack.lqr, stack.target
    f, s = est.first, est.second
    if est.fast is None or not f.initialised or (s is not None and not s.initialised):
        return None
    (y0, y1), y2 = stack.gps_ne, stack.psi_meas
    n = f.nu.tolist()
    if not math.isfinite(y0 + y1 + y2 + n[0] + n[1] + n[2]):  # finite sum: every term finite
        return None
    c = stack.__dict__.get("_lqr_constants")
    if c is None or c[0] is not est or c[1] is not law:
        c = stack._lqr_constants = (est, law, _constants(est, law), np.empty(8))  # + the output buffer
    o, out = s or f, c[3]
    ex, ey, d = laws.heading_frame_error(e, ref)
    fp, op = f.pos, o.pos
    _lqr_steps(*c[2], ex, ey, d, ref.u_ref_mps, y0, y1, y2, fp[0], fp[1], f.psi, f.nu, f.dist,
               op[0], op[1], o.psi, o.nu, o.dist, ref.psi_rad, out)  # fmt: skip
    r = out.tolist()
    f.pos, f.psi = [r[0], r[1]], r[2]
    if s is not None:
        s.pos, s.psi = [r[3], r[4]], r[5]
    return r[6], r[7]


_NO_FF = np.zeros((2, 3))


def fast_update(est, y, u, psi_ref: float) -> None:
    """What DoraEstimator.update does on a step with finite samples and both observers
    initialised (the caller checks)."""
    f, s = est.first, est.second
    two = s is not None
    o = s if two else f
    out = np.empty(8)
    fp, op = f.pos, o.pos
    _steps(f.Ad, f.Bd, f.L, o.L, two, float(u[0]), float(u[1]), y[0], y[1], y[2], fp[0], fp[1], f.psi, f.nu,
           f.dist, op[0], op[1], o.psi, o.nu, o.dist, psi_ref, out)  # fmt: skip
    r = out.tolist()
    f.pos, f.psi = [r[0], r[1]], r[2]
    if two:
        s.pos, s.psi = [r[3], r[4]], r[5]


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
            o._xl = np.zeros_like(o._xl)  # its own step buffer: the check runs beside the flight
    return c


def _random_states(rng, n_dist: int) -> list:
    """Two random observer states (pos, psi, nu, dist) as _copy takes them."""
    return [
        (
            (rng.uniform(-300, 300), rng.uniform(-300, 300)),
            rng.uniform(-7, 7),
            (rng.uniform(-3, 3), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)),
            tuple(rng.uniform(-0.5, 0.5) for _ in range(n_dist)),
        )
        for _ in range(2)
    ]


def agrees(est, n: int = 200, seed: int = 1) -> bool:
    """True if fast_update gives the Python update's observer states bit for bit on n random
    steps of est's observers (its gains), each from a random state and sample."""
    rng = random.Random(seed)
    n_dist = len(est.first.dist)
    for _ in range(n):
        states = _random_states(rng, n_dist)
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


def agrees_lqr(stack, n: int = 200, seed: int = 2) -> bool:
    """True if fast_lqr gives what DoraStack.update's LQR branch does (LqrLaw.update, the
    motor clip, the estimator step) bit for bit on n random cases of the stack's gains: random
    observer states, samples and references, near (linear) and far (the error limited)."""
    rng = random.Random(seed)
    law, est = stack.lqr, stack.estr
    for k in range(n):
        states = _random_states(rng, len(est.first.dist))
        slow, fast = _copy(est, states), _copy(est, states)
        fast.fast = fast_update
        o = slow.second or slow.first
        spread = 30.0 if k % 2 else 2.0
        ref = laws.Reference(
            o.pos[0] + rng.gauss(0, spread), o.pos[1] + rng.gauss(0, spread), rng.uniform(-4, 4), rng.uniform(0, 3)
        )
        gps, psi_m = (o.pos[0] + rng.gauss(0, 3), o.pos[1] + rng.gauss(0, 3)), rng.uniform(-4, 4)
        t1, t2 = law.update(slow.state(), ref, slow.disturbance)
        t1 = min(law.t_max, max(law.t_min, t1))
        t2 = min(law.t_max, max(law.t_min, t2))
        slow.update(gps, psi_m, (t1, t2), ref.psi_rad)
        view = SimpleNamespace(estr=fast, lqr=law, target=ref, gps_ne=gps, psi_meas=psi_m)
        if fast_lqr(view, fast.state()) != (t1, t2) or _fields(slow) != _fields(fast):
            return False
    return True


def checked_lqr(stack, n: int = 200):
    """fast_lqr if it agrees with the stack's Python LQR step (agrees_lqr), else None and a
    warning."""
    if agrees_lqr(stack, n):
        return fast_lqr
    print("warning: the compiled DORA LQR step differs from the Python one; not used", file=sys.stderr)
    return None


def use_compiled(stack) -> bool:
    """Let the DORA stack's estimator step through fast_update and its LQR branch through
    fast_lqr, and each estimator and law a redesign builds once it is checked in turn
    (stack.check_observer, stack.check_lqr). True if in use."""
    est = stack.estr
    fast = checked(est)
    if fast is None:
        return False
    stack.check_observer = lambda e: checked(e, 50)
    est.fast = fast  # a redesign since `est` was read checks its own
    stack.check_lqr = lambda s: checked_lqr(s, 50)
    stack.fast_lqr = checked_lqr(stack)
    return True
