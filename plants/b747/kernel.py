"""The seed 003 747's derivative compiled by numba: `B747Lateral.derivatives`
(plants/b747/model.py) over a constants array k, the same operations in the same order (no
fast-math), so each step is bit for bit the Python one (plants/common/kernels.py
checks it at load). Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from autopilot.frames import wrap_pi

PLANT = 2  # its number in plants/common/kernels.py's RK4

LIMITS = "u0_mps servo_tau_s aileron_max_rad rudder_max_rad aileron_rate_rads rudder_rate_rads".split()


def constants(plant) -> np.ndarray:
    """k: rows i = 0..3 of (A[i], B[i], Bg[i]), 9 numbers each, then LIMITS."""
    rows = [v for i in range(4) for v in (*plant.A[i], *plant.B[i], *plant.Bg[i])]
    return np.array([*rows, *(getattr(plant.params, n) for n in LIMITS)], dtype=np.float64)


@njit(cache=True)
def _clip(v, lim):
    return lim if v > lim else -lim if v < -lim else v


_wrap = njit(cache=True)(wrap_pi)


@njit(cache=True)
def constrain(k, x):
    """B747Lateral.constrain, in place: the surfaces inside their travel, psi in [-pi, pi)."""
    x[7] = _clip(x[7], k[38])
    x[8] = _clip(x[8], k[39])
    x[4] = _wrap(x[4])


@njit(cache=True)
def deriv(k, x, u):
    """B747Lateral.derivatives(t, x, u)."""
    s9 = (x[0], x[1], x[2], x[3], x[7], x[8], u[2], u[3], u[4])  # v p r phi da dr gust
    lat = np.empty(4)
    for i in range(4):
        acc = k[9 * i] * s9[0]
        for j in range(1, 9):
            acc = acc + k[9 * i + j] * s9[j]
        lat[i] = acc
    c, s = math.cos(x[4]), math.sin(x[4])
    dda = (_clip(u[0], k[38]) - x[7]) / k[37]
    ddr = (_clip(u[1], k[39]) - x[8]) / k[37]
    return np.array(
        (
            lat[0],
            lat[1],
            lat[2],
            lat[3],
            x[2],
            k[36] * c - x[0] * s + u[5],
            k[36] * s + x[0] * c + u[6],
            _clip(dda, k[40]),
            _clip(ddr, k[41]),
        )
    )
