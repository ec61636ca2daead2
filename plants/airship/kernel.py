"""The seed 000 airship's derivative and specific force compiled by numba: the expressions
of plants/airship/model.py over a constants array k, in the same order (no fast-math), so
each result is bit for bit the Python one (plants/common/kernels.py checks it at load).
Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plants.airship import model

PLANT = 0  # its number in plants/common/kernels.py's RK4

PARAMS = "air_density_kgpm3 cx1 cx2 cz1 cz2 cz3 cz4 cm1 cm2 cm3 cm4 elevator_surfaces length_m cmq".split()
PARAMS += "cg_forward_m cg_below_cv_m motors_below_cv_m motors_forward_m".split()


def constants(plant) -> np.ndarray:
    """k: PARAMS, then m, mx, mz, weight, buoyancy, the pitch-inertial factor, gravity and the
    inverse mass matrix by rows."""
    p, mi = plant.params, plant._minv
    rest = [plant.m, plant.mx, plant.mz, plant.weight_n, plant.buoyancy_n]
    rest += [plant.m if p.pitch_inertial_uses_mass else 1.0, p.gravity_mps2, *mi[0], *mi[1], *mi[2]]
    return np.array([*(getattr(p, n) for n in PARAMS), *rest], dtype=np.float64)


D2R = math.pi / 180.0
_air = njit(cache=True)(model.air_relative_velocity)
constrain = njit(cache=True)(model.ground_constrain)


@njit(cache=True)
def deriv(k, x, u):
    """Airship.derivatives(t, x, u) as an array (the shared RK4's form)."""
    return np.array(deriv_tuple(k, x, u))


@njit(cache=True)
def deriv_tuple(k, x, u):
    """Airship.derivatives(t, x, u) as a tuple (no array to allocate)."""
    ub, wb, th, q = x[0], x[1], x[2], x[3]
    thrust, mu, de = u[0], u[1] * D2R, u[2] * D2R
    sth, cth = math.sin(th), math.cos(th)
    ua, wa = _air(ub, wb, sth, cth, u)
    vt2 = ua * ua + wa * wa
    qbar = 0.5 * k[0] * vt2
    if vt2 > 0.0:
        a = math.atan2(wa, ua)
        ca, sa, s2a, ch = math.cos(a), math.sin(a), math.sin(2.0 * a), math.cos(0.5 * a)
        xa = qbar * (k[1] * ca * abs(ca) + k[2] * s2a * math.sin(0.5 * a))
        za = qbar * (k[3] * ch * s2a + k[4] * s2a + k[5] * sa * abs(sa) + k[11] * k[6] * de)
        ma = qbar * (k[7] * ch * s2a + k[8] * s2a + k[9] * sa * abs(sa) + k[11] * k[10] * de + k[12] * k[13] * q)
    else:
        xa = za = ma = 0.0
    m, ax, az = k[18], k[14], k[15]
    wb_ = k[21] - k[22]
    gm = (-az * sth - ax * cth) * k[21]
    cmu, smu = math.cos(mu), math.sin(mu)
    pm = 2.0 * thrust * (k[16] * cmu + k[17] * smu)
    fx = xa + -wb_ * sth + 2.0 * thrust * cmu + (-k[20] * wb * q + m * ax * q * q)
    fz = za + wb_ * cth + -2.0 * thrust * smu + (k[19] * q * ub + m * az * q * q)
    fm = ma + gm + pm + -(ax * q * ub + az * wb * q) * k[23]
    return (
        k[25] * fx + k[26] * fz + k[27] * fm,
        k[28] * fx + k[29] * fz + k[30] * fm,
        q,
        k[31] * fx + k[32] * fz + k[33] * fm,
        ub * cth + wb * sth,
        ub * sth - wb * cth,
    )


@njit(cache=True)
def _ahead(x, d, h):
    """x + h d over six components, as a tuple."""
    return (x[0] + h * d[0], x[1] + h * d[1], x[2] + h * d[2], x[3] + h * d[3], x[4] + h * d[4], x[5] + h * d[5])


@njit(cache=True)
def rk4_tuple(k, x, u, dt):
    """plants.common.integrators.rk4_step of the derivative over tuples: the stages
    x + (dt/2) k1, x + (dt/2) k2, x + dt k3, and x + (dt/6) (((k1 + 2 k2) + 2 k3) + 1.0 k4),
    its sum in its order (1.0 * k4 is k4 exactly)."""
    d = deriv_tuple(k, x, u)
    acc = d
    for h, w in ((0.5 * dt, 2.0), (0.5 * dt, 2.0), (dt, 1.0)):
        d = deriv_tuple(k, _ahead(x, d, h), u)
        acc = _ahead(acc, d, w)
    return _ahead(x, acc, dt / 6.0)


@njit(cache=True)
def step(k, x, u, dt):
    """Airship.step(t, x, u, dt) for x and u given as tuples of 6 and 7 numbers (a tuple
    crosses into numba faster than a list becomes an array), then Airship.specific_force_frd
    at the new state (the same u): one 9-tuple."""
    xn = constrain(np.array(rk4_tuple(k, x, u, dt)))
    f = specific_force(k, xn, u)
    return (xn[0], xn[1], xn[2], xn[3], xn[4], xn[5], f[0], f[1], f[2])


@njit(cache=True)
def specific_force(k, x, u):
    """Airship.specific_force_frd(x, u)."""
    d = deriv_tuple(k, x, u)
    ub, wb, th, q = x[0], x[1], x[2], x[3]
    sth, cth = math.sin(th), math.cos(th)
    a_track = d[0] * cth - ub * sth * q + d[1] * sth + wb * cth * q
    a_up = d[0] * sth + ub * cth * q - d[1] * cth + wb * sth * q
    f_t, f_d = a_track, -a_up - k[24]
    return (cth * f_t - sth * f_d, 0.0, sth * f_t + cth * f_d)
