"""The seed 003 747's RK4 step compiled by numba: `B747Lateral.derivatives`
(plants/b747/model.py) written again over a constants array, the same operations in the same
order (no fast-math), so each step is bit for bit the Python one (`B747Lateral.use_compiled_step`
checks it at load). Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def constants(plant) -> np.ndarray:
    """Rows i = 0..3 of (A[i], B[i], Bg[i]) (9 numbers each), then u0, tau, the aileron and
    rudder travel and rate limits."""
    p = plant.params
    rows = [v for i in range(4) for v in (*plant.A[i], *plant.B[i], *plant.Bg[i])]
    lims = [p.aileron_max_rad, p.rudder_max_rad, p.aileron_rate_rads, p.rudder_rate_rads]
    return np.array([*rows, p.u0_mps, p.servo_tau_s, *lims], dtype=np.float64)


@njit(cache=True)
def _clip(v, lim):
    if v > lim:
        return lim
    if v < -lim:
        return -lim
    return v


@njit(cache=True)
def _deriv(k, x0, x1, x2, x3, x4, x7, x8, u):
    v, pr, r, phi, psi = x0, x1, x2, x3, x4
    da, dr = x7, x8
    gv, gp, gr = u[2], u[3], u[4]
    lat = np.empty(4)
    for i in range(4):
        j = 9 * i
        lat[i] = (
            k[j] * v
            + k[j + 1] * pr
            + k[j + 2] * r
            + k[j + 3] * phi
            + k[j + 4] * da
            + k[j + 5] * dr
            + k[j + 6] * gv
            + k[j + 7] * gp
            + k[j + 8] * gr
        )
    u0 = k[36]
    c, s = math.cos(psi), math.sin(psi)
    tau = k[37]
    dda = (_clip(u[0], k[38]) - da) / tau
    ddr = (_clip(u[1], k[39]) - dr) / tau
    return (
        lat[0],
        lat[1],
        lat[2],
        lat[3],
        r,
        u0 * c - v * s + u[5],
        u0 * s + v * c + u[6],
        _clip(dda, k[40]),
        _clip(ddr, k[41]),
    )


@njit(cache=True)
def _at(k, x, d, h, u):
    return _deriv(
        k,
        x[0] + h * d[0],
        x[1] + h * d[1],
        x[2] + h * d[2],
        x[3] + h * d[3],
        x[4] + h * d[4],
        x[7] + h * d[7],
        x[8] + h * d[8],
        u,
    )


@njit(cache=True)
def rk4(k, x, u, dt):
    """plants.common.integrators.rk4_step of B747Lateral.derivatives (before `constrain`)."""
    h2 = 0.5 * dt
    a = _deriv(k, x[0], x[1], x[2], x[3], x[4], x[7], x[8], u)
    b = _at(k, x, a, h2, u)
    c = _at(k, x, b, h2, u)
    d = _at(k, x, c, dt, u)
    h6 = dt / 6.0
    return (
        x[0] + h6 * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0]),
        x[1] + h6 * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1]),
        x[2] + h6 * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2]),
        x[3] + h6 * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3]),
        x[4] + h6 * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4]),
        x[5] + h6 * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5]),
        x[6] + h6 * (a[6] + 2.0 * b[6] + 2.0 * c[6] + d[6]),
        x[7] + h6 * (a[7] + 2.0 * b[7] + 2.0 * c[7] + d[7]),
        x[8] + h6 * (a[8] + 2.0 * b[8] + 2.0 * c[8] + d[8]),
    )
