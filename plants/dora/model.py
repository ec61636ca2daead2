"""Seed 001 DORA airship: the seed's planar model (states x, y, psi, u, v, r) plus a one-axis
altitude model for T3. Pure: no RNG, clock or I/O; wind enters as an input.

Frames: (pn, pe) north/east position of the centre of volume, psi heading from north,
clockwise positive (z down); (u, v) body-axis velocity (forward, right) over the ground; r yaw
rate. The seed writes x = longitude, y = latitude (digest §2.2) and leaves the sense of psi
open; we use NED so MAVLink headings need no conversion. Ground tracks are the same shape.

Equations (deviations from seed 001 Eq.15, each from the digest):
  m11 du/dt = m v r + ma2 v_a r + X_a - c u_a + T1 + T2
  m22 dv/dt = -m u r - ma1 u_a r + Y_a - c v_a
  m33 dr/dt = N_a - (ma2 - ma1) u_a v_a - c_r r + (T1 - T2) d12 / 2
with (u_a, v_a) the air-relative body velocity. The seed's Eq.15 is written with inertial-aligned
velocities and no rotation terms (digest §10 item 10); with body-axis velocities the rigid-body
and added-mass Coriolis terms above are needed, and the yaw row carries the Munk moment
-(ma2 - ma1) u_a v_a of the added mass (see plants/dora/seed.py).
  X_a = s qbar [CX1 cos^2 b + CX2 sin 2b sin(b/2)]
  Y_a =   qbar [CY1 cos(b/2) sin 2b + CY2 sin 2b + CY3 sin b |sin b|]
  N_a = s qbar [CN1 cos(b/2) sin 2b + CN2 sin 2b + CN3 sin b |sin b|] + qbar L CNr r
qbar = rho V_a^2 / 2 in every row (the seed's sqrt in rows 4-5 is a dimensional error, digest
§10 item 7); b = atan2(v_a, |u_a|) is the sideslip against the hull axis (the seed's
arcsin(v/V) is undefined at hover, digest §10 item 5); s = sign(u_a): in reverse flow the hull is
taken as fore-aft symmetric (an approximation of ours, the seed flies nose into the wind).
Yaw from thrust is differential (the seed's (T1 + T2) d12 cannot yaw; digest §2.6).
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass

from plants.common.environment import one_minus_cos
from plants.common.integrators import rk4_step
from plants.dora.seed import SEED_001, DoraParams

STATE_NAMES = ("pn_m", "pe_m", "psi_rad", "u_mps", "v_mps", "r_rads", "h_m", "w_up_mps")
INPUT_NAMES = ("t1_n", "t2_n", "t3_n", "wind_n_mps", "wind_e_mps")
HORIZONTAL_STATES = STATE_NAMES[:6]
HORIZONTAL_INPUTS = INPUT_NAMES[:2]

# The seed's linearisation point (§3.1 L163, digest §4): x = y = psi = 0, u = v = 3 m/s, r = 0
SEED_OPERATING_POINT = (0.0, 0.0, 0.0, 3.0, 3.0, 0.0)
# Our flying design point: at rest over the ground, nose into a 3 m/s wind (design.py explains)
HOVER_POINT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

GROUND_FRICTION_PER_S = 5.0  # horizontal velocity decay while resting on the ground


@dataclass(frozen=True)
class SeedWind:
    """Seed §6 L297-L301: 4 m/s from 15 deg off the initial nose from t = 3 s, turning to 5 deg
    at t = 30 s; onset and turn follow Eq.35's 1-cosine with the gust length dm taken as time
    (the seed gives no dm; we use ramp_s = 5 s, 20 m at 4 m/s). Directions are where the wind
    comes from, clockwise from north (the initial heading)."""

    speed_mps: float = 4.0
    dir1_deg: float = 15.0
    dir2_deg: float = 5.0
    t_on_s: float = 3.0
    t_turn_s: float = 30.0
    ramp_s: float = 5.0

    def __call__(self, t_s: float) -> tuple[float, float]:
        mag = self.speed_mps * one_minus_cos(t_s - self.t_on_s, self.ramp_s)
        k = one_minus_cos(t_s - self.t_turn_s, self.ramp_s)
        d = math.radians(self.dir1_deg + k * (self.dir2_deg - self.dir1_deg))
        return -mag * math.cos(d), -mag * math.sin(d)


def ground_contact(
    h: float, w: float, fz: float, uu: float, vv: float, r: float, du: float, dv: float, dr: float, dw: float
):
    """(du, dv, dr, dh, dw): the airborne rates, or resting on the ground (h <= 0, not
    climbing): no sinking, horizontal motion dies out. Plain floats, so the compiled kernel
    (plants/dora/kernel.py) compiles this same function."""
    dh = w
    if h <= 0.0 and (w < 0.0 or (w == 0.0 and fz <= 0.0)):
        dh, dw = 0.0, -w * GROUND_FRICTION_PER_S
        if fz <= 0.0:
            du, dv, dr = (-uu * GROUND_FRICTION_PER_S, -vv * GROUND_FRICTION_PER_S, -r * GROUND_FRICTION_PER_S)
    return du, dv, dr, dh, dw


def check_cases() -> list[tuple]:
    """Random (t, x, u, dt) around the flight envelope, on the ground and in still air, on
    which the compiled step is checked against this one (plants/common/kernels.py)."""
    rng = random.Random(1)
    cases = []
    for i in range(200):
        x = [rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0), rng.uniform(-4.0, 4.0)]
        x += [rng.uniform(-3.0, 3.0), rng.uniform(-1.0, 1.0), rng.uniform(-0.5, 0.5)]
        x += [rng.uniform(-0.2, 20.0) if i % 4 else 0.0, rng.uniform(-1.0, 1.0) if i % 5 else 0.0]
        u = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0)]
        u += [rng.uniform(-6.0, 6.0), rng.uniform(-6.0, 6.0)] if i % 7 else [0.0, 0.0]
        if i % 7 == 0:
            x[3] = x[4] = 0.0  # in still air at rest: no aerodynamic force
        cases.append((0.0, x, u, 0.01))
    return cases


class Dora:
    """Truth physics of the DORA airship; see plants/dora/seed.py for the numbers."""

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, params: DoraParams = SEED_001) -> None:
        self.params = params
        p = params
        self._m = p.mass_kg
        self._m11, self._m22, self._m33 = p.m11_kg, p.m22_kg, p.m33_kgm2
        self._ma1, self._ma2 = self._m11 - self._m, self._m22 - self._m
        self._mh = p.m22_kg  # heave added mass = sway added mass (axisymmetric hull)
        self._half_rho = 0.5 * p.rho_kgpm3
        self._arm = 0.5 * p.d12_m

    def initial_state(self, h_m: float = 0.0, psi_rad: float = 0.0) -> list[float]:
        """At rest at the origin, at height h_m above home."""
        return [0.0, 0.0, psi_rad, 0.0, 0.0, 0.0, h_m, 0.0]

    def clamp_inputs(self, t1: float, t2: float, t3: float) -> tuple[float, float, float]:
        """Thrust limits of the motors (what a real ESC + propeller can give)."""
        p = self.params
        lo, hi, t3_max = p.thrust_min_n, p.thrust_max_n, p.t3_max_n
        # min(hi, max(lo, t)) with the builtins' choices spelt out: the same results, faster
        t1, t2, t3 = (t1 if t1 > lo else lo), (t2 if t2 > lo else lo), (t3 if t3 > -t3_max else -t3_max)
        return (t1 if t1 < hi else hi), (t2 if t2 < hi else hi), (t3 if t3 < t3_max else t3_max)

    def aero(self, ua: float, va: float, r: float) -> tuple[float, float, float]:
        """Aerodynamic (X, Y, N) in body axes for air-relative body velocity (ua, va)."""
        p = self.params
        vt2 = ua * ua + va * va
        qbar = self._half_rho * vt2
        if vt2 < 1e-12:
            return 0.0, 0.0, 0.0
        s = 1.0 if ua >= 0.0 else -1.0
        b = math.atan2(va, abs(ua))
        sb, cb = math.sin(b), math.cos(b)
        s2b = 2.0 * sb * cb
        ch = math.cos(0.5 * b)
        sabs = sb * abs(sb)
        X = s * qbar * (p.cx1_m2 * cb * cb + p.cx2_m2 * s2b * math.sin(0.5 * b))
        Y = qbar * (p.cy1_m2 * ch * s2b + p.cy2_m2 * s2b + p.cy3_m2 * sabs)
        N = s * qbar * (p.cn1_m3 * ch * s2b + p.cn2_m3 * s2b + p.cn3_m3 * sabs) + qbar * p.length_m * p.cnr_m2s * r
        return X, Y, N

    def derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """dx/dt for state x (STATE_NAMES) and input u (INPUT_NAMES); thrusts are used as given
        (the caller clamps them with `clamp_inputs`)."""
        pn, pe, psi, uu, vv, r, h, w = x
        t1, t2, t3, wn, we = u
        p = self.params
        c, s = math.cos(psi), math.sin(psi)
        ua = uu - (wn * c + we * s)
        va = vv - (-wn * s + we * c)
        Xa, Ya, Na = self.aero(ua, va, r)
        m = self._m
        du = (m * vv * r + self._ma2 * va * r + Xa - p.lin_damp_uv_nspm * ua + t1 + t2) / self._m11
        dv = (-m * uu * r - self._ma1 * ua * r + Ya - p.lin_damp_uv_nspm * va) / self._m22
        munk = -(self._ma2 - self._ma1) * ua * va if p.munk_moment else 0.0
        yaw = (t1 + t2) * p.d12_m if p.seed_yaw_sum else (t1 - t2) * self._arm
        dr = (Na + munk - p.lin_damp_r_nmsprad * r + yaw) / self._m33
        fz = (
            t3 - p.heaviness_kg * p.gravity_mps2 - self._half_rho * p.heave_cda_m2 * abs(w) * w - p.lin_damp_uv_nspm * w
        )
        du, dv, dr, dh, dw = ground_contact(h, w, fz, uu, vv, r, du, dv, dr, fz / self._mh)
        return [uu * c - vv * s, uu * s + vv * c, r, du, dv, dr, dh, dw]

    def step(self, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
        """One classic RK4 step with u held (plants.common.integrators)."""
        return rk4_step(self.derivatives, t_s, x, u, dt_s)

    def horizontal_derivatives(
        self, t_s: float, x6: Sequence[float], u2: Sequence[float], wind_n_mps: float = 0.0, wind_e_mps: float = 0.0
    ) -> list[float]:
        """The seed's 6-state model (x, y, psi, u, v, r) with inputs (T1, T2), airborne, in a
        steady wind (still air by default): the function the seed linearises (§3.1)."""
        return self.derivatives(t_s, [*x6, 100.0, 0.0], [u2[0], u2[1], 0.0, wind_n_mps, wind_e_mps])[:6]

    def headwind_model(self, airspeed_mps: float):
        """The planar model hovering nose-north in a wind from the north of airspeed_mps:
        f(t, x6, u2) for a linearisation at x6 = 0 (ground speed 0, airspeed along the nose)."""
        return lambda t, x6, u2: self.horizontal_derivatives(t, x6, u2, -airspeed_mps, 0.0)
