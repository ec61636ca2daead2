"""The seed 000 airship's RK4 step and specific force compiled by numba: the expressions of
plants/airship/model.py written again over a constants array, in the same order (no
fast-math), so each result is bit for bit the Python one (`Airship.use_compiled_step`
checks it at load). Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# the constants array k (`constants(plant)`)
FIELDS = (
    "rho cx1 cx2 cz1 cz2 cz3 cz4 cm1 cm2 cm3 cm4 surfaces length cmq ax az mot_below mot_fwd "
    "m mx mz weight buoyancy fm_mass g m00 m01 m02 m10 m11 m12 m20 m21 m22"
).split()


def constants(plant) -> np.ndarray:
    """The plant's numbers in FIELDS order."""
    p, mi = plant.params, plant._minv
    return np.array(
        [
            p.air_density_kgpm3,
            p.cx1,
            p.cx2,
            p.cz1,
            p.cz2,
            p.cz3,
            p.cz4,
            p.cm1,
            p.cm2,
            p.cm3,
            p.cm4,
            p.elevator_surfaces,
            p.length_m,
            p.cmq,
            p.cg_forward_m,
            p.cg_below_cv_m,
            p.motors_below_cv_m,
            p.motors_forward_m,
            plant.m,
            plant.mx,
            plant.mz,
            plant.weight_n,
            plant.buoyancy_n,
            plant.m if p.pitch_inertial_uses_mass else 1.0,
            p.gravity_mps2,
            *mi[0],
            *mi[1],
            *mi[2],
        ],
        dtype=np.float64,
    )


D2R = math.pi / 180.0


@njit(cache=True)
def _deriv(k, x0, x1, x2, x3, u):
    ub, wb, th, q = x0, x1, x2, x3
    thrust, mu, de = u[0], u[1] * D2R, u[2] * D2R
    sth, cth = math.sin(th), math.cos(th)
    ua = ub - (u[3] * cth - u[4] * sth) - u[5]
    wa = wb - (u[3] * sth + u[4] * cth) - u[6]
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
    gx = -wb_ * sth
    gz = wb_ * cth
    gm = (-az * sth - ax * cth) * k[21]
    cmu, smu = math.cos(mu), math.sin(mu)
    px = 2.0 * thrust * cmu
    pz = -2.0 * thrust * smu
    pm = 2.0 * thrust * (k[16] * cmu + k[17] * smu)
    fx = -k[20] * wb * q + m * ax * q * q
    fz = k[19] * q * ub + m * az * q * q
    fm = -(ax * q * ub + az * wb * q) * k[23]
    fx, fz, fm = xa + gx + px + fx, za + gz + pz + fz, ma + gm + pm + fm
    return (
        k[25] * fx + k[26] * fz + k[27] * fm,
        k[28] * fx + k[29] * fz + k[30] * fm,
        q,
        k[31] * fx + k[32] * fz + k[33] * fm,
        ub * cth + wb * sth,
        ub * sth - wb * cth,
        sth,
        cth,
    )


@njit(cache=True)
def rk4(k, x, u, dt):
    """plants.common.integrators.rk4_step of Airship.derivatives (before the ground constraint)."""
    h2 = 0.5 * dt
    a = _deriv(k, x[0], x[1], x[2], x[3], u)
    b = _deriv(k, x[0] + h2 * a[0], x[1] + h2 * a[1], x[2] + h2 * a[2], x[3] + h2 * a[3], u)
    c = _deriv(k, x[0] + h2 * b[0], x[1] + h2 * b[1], x[2] + h2 * b[2], x[3] + h2 * b[3], u)
    d = _deriv(k, x[0] + dt * c[0], x[1] + dt * c[1], x[2] + dt * c[2], x[3] + dt * c[3], u)
    h6 = dt / 6.0
    return (
        x[0] + h6 * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0]),
        x[1] + h6 * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1]),
        x[2] + h6 * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2]),
        x[3] + h6 * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3]),
        x[4] + h6 * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4]),
        x[5] + h6 * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5]),
    )


@njit(cache=True)
def specific_force(k, x, u):
    """Airship.specific_force_frd."""
    d = _deriv(k, x[0], x[1], x[2], x[3], u)
    ub, wb, q = x[0], x[1], x[3]
    sth, cth = d[6], d[7]
    a_track = d[0] * cth - ub * sth * q + d[1] * sth + wb * cth * q
    a_up = d[0] * sth + ub * cth * q - d[1] * cth + wb * sth * q
    f_t, f_d = a_track, -a_up - k[24]
    return (cth * f_t - sth * f_d, 0.0, sth * f_t + cth * f_d)
