"""The 747's state-feedback tick (LateralController.update on the pole-placement or LQR law:
reference model, feedback, observer) compiled by numba: laws.reference_step, feedback and
observer_step are compiled from their own source, so the operations and their order are the
Python ones, and numba hands the small products to the same OpenBLAS kernels numpy's @ uses;
one call instead of about twenty. `checked(ctl)` compares it bit for bit with the Python tick
on random cases with the controller's own gains before it is used, so a swap in mid-flight
leaves the trajectory as it was. Imports numba: load it through plants.common.compiled.kernel
only."""

from __future__ import annotations

import copy
import math
import random
import sys
from types import SimpleNamespace

import numpy as np
from numba import njit

from autopilot.vehicles.b747 import laws

_reference = njit(cache=True)(laws.reference_step)
_feedback = njit(cache=True)(laws.feedback)
_observer = njit(cache=True)(laws.observer_step)
_NO_COEF = (np.zeros((2, 4)), np.zeros(4))  # the reference's arrays when there is none


@njit(cache=True)
def sf_step(
    use_ref, wn, phi_per_r, pdot_max, p_max, dt, u_coef, r_coef, x_per_r, u_per_r, K, u_max, F, G,
    x, r_ref, phi, p, r, xhat, y0, y1, out,
):  # fmt: skip
    """StateFeedback.update then Observer.update: (phi, p, r) = the reference's state, (wn,
    phi_per_r, pdot_max, p_max, dt) its constants. Writes the surfaces and the reference's
    next state into out[0:5] and the observer's next estimate into xhat (in place; x may be
    xhat itself: it is read before)."""
    if use_ref:
        x_ref, u_ref, rs = _reference(phi, p, r, r_ref, wn, phi_per_r, pdot_max, p_max, dt, u_coef, r_coef)
        out[2], out[3], out[4] = rs
    else:
        x_ref, u_ref = r_ref * x_per_r, r_ref * u_per_r
    u = _feedback(K, x, x_ref, u_ref, u_max)
    out[0], out[1] = u
    if math.isfinite(u[0]) and math.isfinite(u[1]) and math.isfinite(y0) and math.isfinite(y1):
        xhat[:] = _observer(F, G, xhat, u[0], u[1], y0, y1)


def _constants(fb, obs) -> tuple:
    """sf_step's arguments that stay for one feedback law and observer (gains, limits)."""
    ref, trim = fb.reference, fb.trim
    if ref is None:
        rc, (u_coef, r_coef) = (0.0, 0.0, 0.0, 0.0, 0.0), _NO_COEF
    else:
        rc, (u_coef, r_coef) = (
            (ref.wn, ref.trim.phi_per_r, ref.pdot_max, ref.p_max, ref.dt),
            (ref.ref.u_coef, ref.ref.r_coef),
        )
    return (ref is not None, *rc, u_coef, r_coef, trim.x_per_r, trim.u_per_r, fb.K, np.array(fb.u_max), obs.F, obs.G)


def fast_update(ctl, x, r_ref: float, measured) -> tuple[float, float]:
    """What LateralController.update does on a state-feedback tick once x (measured or
    estimated; None: the observer's estimate) is chosen and the reference model started."""
    fb, obs = ctl._feedback, ctl._observer
    ref = fb.reference
    c = ctl.__dict__.get("_kernel_constants")
    if c is None or c[0] is not fb or c[1] is not obs:
        c = ctl._kernel_constants = (fb, obs, _constants(fb, obs), np.empty(5))  # + the output buffer
    xhat, out = obs.xhat, c[3]
    rs = (ref.phi, ref.p, ref.r) if ref is not None else (0.0, 0.0, 0.0)
    sf_step(*c[2], xhat if x is None else x.vector(), r_ref, *rs, xhat, measured.v_mps, measured.r_rads, out)
    u0, u1, phi, p, r = out.tolist()
    if ref is not None:
        ref.phi, ref.p, ref.r = phi, p, r
    return u0, u1


def _copy(ctl, ref_state, xhat):
    """A stand-in for ctl with its own reference state (None: no reference) and observer
    estimate, sharing ctl's gain matrices as they are (their layouts decide the bits)."""
    fb, obs = copy.copy(ctl._feedback), copy.copy(ctl._observer)
    if fb.reference is not None and ref_state is not None:
        fb.reference = copy.copy(fb.reference)
        fb.reference.phi, fb.reference.p, fb.reference.r = ref_state
    else:
        fb.reference = None
    obs.xhat = np.array(xhat)
    return SimpleNamespace(_feedback=fb, _observer=obs)


def agrees(ctl, n: int = 200, seed: int = 1) -> bool:
    """True if fast_update gives the Python tick's surfaces, reference state and observer
    estimate bit for bit on n random ticks with ctl's gains (with and without a reference, on
    a given state and on the observer's estimate)."""
    rng = random.Random(seed)
    for i in range(n):
        ref_state = tuple(rng.uniform(-0.6, 0.6) for _ in range(3)) if i % 4 != 3 else None
        xhat = [rng.uniform(-3, 3), rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(-0.6, 0.6)]
        slow, fast = _copy(ctl, ref_state, xhat), _copy(ctl, ref_state, xhat)
        x = laws.LateralState(rng.uniform(-3, 3), rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(-1, 1))
        on_estimate = i % 2 == 1  # x is the observer's estimate: fast_update reads it there (None)
        if on_estimate:
            x = slow._observer.estimate()
        meas = laws.LateralState(rng.uniform(-3, 3), 0.0, rng.uniform(-0.1, 0.1), 0.0)
        r_ref = rng.uniform(-0.05, 0.05)
        u = slow._feedback.update(x, r_ref)
        slow._observer.update(u, (meas.v_mps, meas.r_rads))
        got = fast_update(fast, None if on_estimate else x, r_ref, meas)
        refs = [(m._feedback.reference.phi, m._feedback.reference.p, m._feedback.reference.r)
                for m in (slow, fast) if m._feedback.reference is not None]  # fmt: skip
        if got != u or slow._observer.xhat.tolist() != fast._observer.xhat.tolist() or refs[:1] != refs[1:]:
            return False
    return True


def checked(ctl, n: int = 200):
    """fast_update if it agrees with ctl's Python tick, else None and a warning."""
    if agrees(ctl, n):
        return fast_update
    print("warning: the compiled 747 state-feedback tick differs from the Python one; not used", file=sys.stderr)
    return None
