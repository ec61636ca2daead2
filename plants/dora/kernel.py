"""The DORA plant's derivative compiled by numba: `Dora.derivatives` and `aero`
(plants/dora/model.py) over a constants array k, the same operations in the same order (no
fast-math), so each step is bit for bit the Python one (plants/common/kernels.py checks it at
load); the ground contact is the model's own `ground_contact`, compiled. Imports numba: load
it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plants.dora import model

PLANT = 1  # its number in plants/common/kernels.py's RK4

PARAMS = "cx1_m2 cx2_m2 cy1_m2 cy2_m2 cy3_m2 cn1_m3 cn2_m3 cn3_m3 length_m cnr_m2s".split()
ATTRS = "_m _ma1 _ma2 _m11 _m22 _m33 _mh".split()
MORE = "lin_damp_uv_nspm lin_damp_r_nmsprad munk_moment seed_yaw_sum d12_m".split()

_ground = njit(cache=True)(model.ground_contact)


def constants(plant) -> np.ndarray:
    """k: half rho, PARAMS, ATTRS, MORE, the arm, heaviness, gravity, heave CdA."""
    p = plant.params
    vals = [plant._half_rho, *(getattr(p, n) for n in PARAMS), *(getattr(plant, n) for n in ATTRS)]
    vals += [float(getattr(p, n)) for n in MORE] + [plant._arm, p.heaviness_kg, p.gravity_mps2, p.heave_cda_m2]
    return np.array(vals, dtype=np.float64)


@njit(cache=True)
def deriv(k, x, u):
    """Dora.derivatives(t, x, u)."""
    psi, uu, vv, r, h, w = x[2], x[3], x[4], x[5], x[6], x[7]
    t1, t2, t3, wn, we = u[0], u[1], u[2], u[3], u[4]
    c, s = math.cos(psi), math.sin(psi)
    ua = uu - (wn * c + we * s)
    va = vv - (-wn * s + we * c)
    vt2 = ua * ua + va * va
    qbar = k[0] * vt2
    Xa = Ya = Na = 0.0
    if not vt2 < 1e-12:
        sg = 1.0 if ua >= 0.0 else -1.0
        b = math.atan2(va, abs(ua))
        sb, cb = math.sin(b), math.cos(b)
        s2b = 2.0 * sb * cb
        ch, sabs = math.cos(0.5 * b), sb * abs(sb)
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
    du, dv, dr, dh, dw = _ground(h, w, fz, uu, vv, r, du, dv, dr, fz / k[17])
    return np.array((uu * c - vv * s, uu * s + vv * c, r, du, dv, dr, dh, dw))
