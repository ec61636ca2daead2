"""The DORA plant's RK4 step compiled by numba: `Dora.derivatives` and `aero`
(plants/dora/model.py) written again over a constants array, the same operations in the
same order (no fast-math), so each step is bit for bit the Python one (`Dora.use_compiled_step`
checks it at load). Imports numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plants.dora.model import GROUND_FRICTION_PER_S as FRICTION

FIELDS = (
    "half_rho cx1 cx2 cy1 cy2 cy3 cn1 cn2 cn3 length cnr m ma1 ma2 m11 m22 m33 mh damp_uv damp_r "
    "munk seed_yaw d12 arm heaviness g heave_cda"
).split()


def constants(plant) -> np.ndarray:
    """The plant's numbers in FIELDS order."""
    p = plant.params
    return np.array(
        [
            plant._half_rho,
            p.cx1_m2,
            p.cx2_m2,
            p.cy1_m2,
            p.cy2_m2,
            p.cy3_m2,
            p.cn1_m3,
            p.cn2_m3,
            p.cn3_m3,
            p.length_m,
            p.cnr_m2s,
            plant._m,
            plant._ma1,
            plant._ma2,
            plant._m11,
            plant._m22,
            plant._m33,
            plant._mh,
            p.lin_damp_uv_nspm,
            p.lin_damp_r_nmsprad,
            1.0 if p.munk_moment else 0.0,
            1.0 if p.seed_yaw_sum else 0.0,
            p.d12_m,
            plant._arm,
            p.heaviness_kg,
            p.gravity_mps2,
            p.heave_cda_m2,
        ],
        dtype=np.float64,
    )


@njit(cache=True)
def _deriv(k, x, u):
    pn, pe, psi, uu, vv, r, h, w = x
    t1, t2, t3, wn, we = u
    c, s = math.cos(psi), math.sin(psi)
    ua = uu - (wn * c + we * s)
    va = vv - (-wn * s + we * c)
    vt2 = ua * ua + va * va
    qbar = k[0] * vt2
    if vt2 < 1e-12:
        Xa, Ya, Na = 0.0, 0.0, 0.0
    else:
        sg = 1.0 if ua >= 0.0 else -1.0
        b = math.atan2(va, abs(ua))
        sb, cb = math.sin(b), math.cos(b)
        s2b = 2.0 * sb * cb
        ch = math.cos(0.5 * b)
        sabs = sb * abs(sb)
        Xa = sg * qbar * (k[1] * cb * cb + k[2] * s2b * math.sin(0.5 * b))
        Ya = qbar * (k[3] * ch * s2b + k[4] * s2b + k[5] * sabs)
        Na = sg * qbar * (k[6] * ch * s2b + k[7] * s2b + k[8] * sabs) + qbar * k[9] * k[10] * r
    m = k[11]
    du = (m * vv * r + k[13] * va * r + Xa - k[18] * ua + t1 + t2) / k[14]
    dv = (-m * uu * r - k[12] * ua * r + Ya - k[18] * va) / k[15]
    munk = -(k[13] - k[12]) * ua * va if k[20] != 0.0 else 0.0
    yaw = (t1 + t2) * k[22] if k[21] != 0.0 else (t1 - t2) * k[23]
    dr = (Na + munk - k[19] * r + yaw) / k[16]
    fz = t3 - k[24] * k[25] - k[0] * k[26] * abs(w) * w - k[18] * w
    dw = fz / k[17]
    dh = w
    dpn = uu * c - vv * s
    dpe = uu * s + vv * c
    if h <= 0.0 and (w < 0.0 or (w == 0.0 and fz <= 0.0)):
        dh, dw = 0.0, -w * FRICTION
        if fz <= 0.0:
            du, dv, dr = (-uu * FRICTION, -vv * FRICTION, -r * FRICTION)
    return (dpn, dpe, r, du, dv, dr, dh, dw)


@njit(cache=True)
def rk4(k, x, u, dt):
    """plants.common.integrators.rk4_step of Dora.derivatives."""
    h2 = 0.5 * dt
    a = _deriv(k, x, u)
    b = _deriv(
        k,
        (
            x[0] + h2 * a[0],
            x[1] + h2 * a[1],
            x[2] + h2 * a[2],
            x[3] + h2 * a[3],
            x[4] + h2 * a[4],
            x[5] + h2 * a[5],
            x[6] + h2 * a[6],
            x[7] + h2 * a[7],
        ),
        u,
    )
    c = _deriv(
        k,
        (
            x[0] + h2 * b[0],
            x[1] + h2 * b[1],
            x[2] + h2 * b[2],
            x[3] + h2 * b[3],
            x[4] + h2 * b[4],
            x[5] + h2 * b[5],
            x[6] + h2 * b[6],
            x[7] + h2 * b[7],
        ),
        u,
    )
    d = _deriv(
        k,
        (
            x[0] + dt * c[0],
            x[1] + dt * c[1],
            x[2] + dt * c[2],
            x[3] + dt * c[3],
            x[4] + dt * c[4],
            x[5] + dt * c[5],
            x[6] + dt * c[6],
            x[7] + dt * c[7],
        ),
        u,
    )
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
    )
