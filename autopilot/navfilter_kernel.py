"""The estimator's hot steps compiled by numba: its attitude step (estimation.attitude_step,
the same source) and, for the navigation filter, filterpy's KalmanFilter.predict and update:
the same products (np.dot, which numba hands to the same OpenBLAS kernels numpy uses), sums and
order as filterpy 2.0's code, in one call each instead of twenty numpy calls. The GPS's 5 x 5
innovation inverse is solve(S, I), LAPACK's gesv as numpy's inv (numba's own inv is another
routine); the baro's 1 x 1 is 1 / s, as autopilot.estimation._inv.
Estimator.use_compiled_filter checks the results bit for bit against the Python ones
(filterpy's) on random cases before it swaps them in, so a swap in mid-flight leaves the
trajectory as it was. Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import random

import numpy as np
from numba import njit

from autopilot import estimation

attitude_step = njit(cache=True)(estimation.attitude_step)


@njit(cache=True)
def predict(F, B, Q, x, P, u):
    """x = F x + B u, P = F P F' + Q (filterpy's alpha_sq is 1: its product is exact)."""
    xn = np.dot(F, x) + np.dot(B, u)
    Pn = np.dot(np.dot(F, P), F.T) + Q
    return xn, Pn


@njit(cache=True)
def innovation(H, R, x, P, z):
    """y = z - H x, P H' and S = H P H' + R."""
    y = z - np.dot(H, x)
    PHT = np.dot(P, H.T)
    S = np.dot(H, PHT) + R
    return y, PHT, S


@njit(cache=True)
def correct(H, R, I, x, P, y, PHT, SI):
    """K = P H' S^-1, x + K y and the Joseph form (I - K H) P (I - K H)' + K R K'."""
    K = np.dot(PHT, SI)
    xn = x + np.dot(K, y)
    I_KH = I - np.dot(K, H)
    Pn = np.dot(np.dot(I_KH, P), I_KH.T) + np.dot(np.dot(K, R), K.T)
    return xn, Pn


@njit(cache=True)
def update(H, R, I, x, P, z):
    """The whole update: S^-1 is 1 / s for a one-row H (the baro), else gesv's solve(S, I)."""
    y, PHT, S = innovation(H, R, x, P, z)
    if S.shape[0] == 1:
        SI = np.empty((1, 1))
        SI[0, 0] = 1.0 / S[0, 0]
    else:
        SI = np.ascontiguousarray(np.linalg.solve(S, np.eye(S.shape[0])))
    return correct(H, R, I, x, P, y, PHT, SI)


def fast_methods(kf) -> dict:
    """predict(u) and update(z, R, H) for the filterpy filter `kf`, writing kf.x and kf.P
    only (nothing reads the priors, gains or residuals filterpy also keeps)."""
    F, B, Q, I = kf.F, kf.B, kf.Q, kf._I

    def fast_predict(u=None) -> None:
        kf.x, kf.P = predict(F, B, Q, kf.x, kf.P, u)

    def fast_update(z, R=None, H=None) -> None:
        kf.x, kf.P = update(H, R, I, kf.x, kf.P, z)

    return {"predict": fast_predict, "update": fast_update}


def random_cases(n: int, seed: int = 1) -> list[tuple]:
    """n (x, P, u, z5, z1) with P symmetric positive definite, at the scales a flight sees."""
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(n):
        a = rng.normal(size=(6, 6)) * 10.0 ** rng.uniform(-3, 1)
        P = a @ a.T + np.diag(rng.uniform(1e-4, 10.0, 6))
        x = rng.normal(size=6) * 10.0 ** rng.uniform(-2, 3)
        cases.append((x, P, rng.normal(size=3), x[[0, 1, 3, 4, 5]] + rng.normal(size=5), x[2:3] + rng.normal(size=1)))
    return cases


def agrees(reference, kf, gps: tuple, baro: tuple, n: int = 100, methods=fast_methods) -> bool:
    """True if `methods(kf)` (fast_methods) give filterpy's x and P bit for bit on n random
    cases of predict, GPS update (gps = (R, H)) and baro update (baro = (R, H)), each from the
    same state; `reference` is a filterpy filter built as kf was (the library's methods)."""
    fast = methods(kf)
    for x, P, u, z5, z1 in random_cases(n):
        for call, args, kw in (
            ("predict", (), {"u": u}),
            ("update", (z5,), {"R": gps[0], "H": gps[1]}),
            ("update", (z1,), {"R": baro[0], "H": baro[1]}),
        ):
            reference.x, reference.P = x.copy(), P.copy()
            kf.x, kf.P = x.copy(), P.copy()
            getattr(reference, call)(*args, **kw)
            fast[call](*args, **kw)
            if not (np.array_equal(reference.x, kf.x) and np.array_equal(reference.P, kf.P)):
                return False
    return True


def attitude_agrees(n: int = 300, seed: int = 1) -> bool:
    """True if the compiled attitude_step gives the Python one's result on n random cases
    (unit quaternions, rates, specific forces inside and outside the tilt-correction band)."""
    rng = random.Random(seed)
    for _ in range(n):
        q = [rng.gauss(0, 1) for _ in range(4)]
        norm = sum(v * v for v in q) ** 0.5
        vec = lambda s: tuple(rng.uniform(-s, s) for _ in range(3))  # noqa: E731
        f = (rng.gauss(0, 2), rng.gauss(0, 2), -rng.uniform(0.0, 2.0) * estimation.GRAVITY_MPS2)
        args = (tuple(v / norm for v in q), vec(0.05), vec(3.0), f, vec(3.0), vec(0.1), 0.3, 0.02 / 400, 1 / 400)
        if attitude_step(*args) != estimation.attitude_step(*args):
            return False
    return True
