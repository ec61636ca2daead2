"""Seed 000 airship: longitudinal (vertical-plane) rigid-body model with virtual masses and
parametric aerodynamics (seed App. D `xdot_long.m` with the digest §2.5 reconstruction).

State x (6): u, w body velocities (m/s, FRD, ground-relative), theta pitch (rad), q pitch rate
(rad/s), x_e along-track position (m), h altitude above the ground (m, up).
Inputs u (7): thrust per motor (N), vectoring angle mu (deg), elevator (deg), then the air
velocity: steady wind along the track and down (m/s, earth axes) and a gust along body X and
body Z (m/s, the air's velocity, so +gust_u is a tailwind). The aerodynamics see the air-relative
velocity; the inertial and kinematic terms the ground-relative one. Pure: no RNG, clock or I/O.
The first three inputs must already be inside the actuator envelope (`AirshipActuators`).
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

from plants.airship.seed import SEED_000, AirshipParams
from plants.common.integrators import rk4_step

STATE_NAMES = ("u_mps", "w_mps", "theta_rad", "q_rads", "xe_m", "h_m")
INPUT_NAMES = ("thrust_n", "mu_deg", "elevator_deg", "wind_x_mps", "wind_d_mps", "gust_u_mps", "gust_w_mps")
CONTROL_INPUTS = 3
D2R = math.pi / 180.0


def air_relative_velocity(ub: float, wb: float, sth: float, cth: float, u: Sequence[float]) -> tuple[float, float]:
    """Body-axis (u, w) of the air-relative velocity at pitch sin/cos (sth, cth): the ground
    velocity less the earth wind (along track, down) turned into body axes, less the gust.
    Plain floats, so plants/airship/kernel.py compiles this same function."""
    return ub - (u[3] * cth - u[4] * sth) - u[5], wb - (u[3] * sth + u[4] * cth) - u[6]


def ground_constrain(x):
    """The state x (changed in place and returned) held on or above the ground: h >= 0, and
    on the ground no velocity into it (the along-ground part is kept). Indexing only, so
    plants/airship/kernel.py compiles this same function."""
    if x[5] < 0.0:
        x[5] = 0.0
        th = x[2]
        sth, cth = math.sin(th), math.cos(th)
        vt = x[0] * cth + x[1] * sth
        vh = x[0] * sth - x[1] * cth
        if vh < 0.0:
            x[0], x[1] = vt * cth, vt * sth
    return x


class Airship:
    """Truth physics of the seed 000 airship; constants in plants/airship/seed.py."""

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, params: AirshipParams = SEED_000) -> None:
        self.params = p = params
        self.m = p.mass_kg
        self.mx, self.mz, self.jy = p.virtual_masses()
        m, ax, az = self.m, p.cg_forward_m, p.cg_below_cv_m
        mass = [[self.mx, 0.0, m * az], [0.0, self.mz, -m * ax], [m * az, -m * ax, self.jy]]
        self._minv = _inv3(mass)
        self.weight_n = m * p.gravity_mps2
        self.buoyancy_n = p.air_density_kgpm3 * p.volume_m3 * p.gravity_mps2

    def initial_state(self) -> list[float]:
        """At rest on the ground, level."""
        return [0.0] * 6

    # -- model ----------------------------------------------------------------------------------
    def _constants(self) -> tuple:
        """The products of constants the model uses, each formed as its expression forms it
        (a * b * x is (a * b) * x), so that taking them from here gives the same bits."""
        p, m = self.params, self.m
        ax, az = p.cg_forward_m, p.cg_below_cv_m
        wb_ = self.weight_n - self.buoyancy_n
        return (
            (0.5 * p.air_density_kgpm3, p.cx1, p.cx2, p.cz1, p.cz2, p.cz3, p.elevator_surfaces * p.cz4),
            (p.cm1, p.cm2, p.cm3, p.elevator_surfaces * p.cm4, p.length_m * p.cmq),
            (ax, az, -az, -wb_, wb_, self.weight_n, p.motors_below_cv_m, p.motors_forward_m),
            (-self.mz, m * ax, self.mx, m * az, m if p.pitch_inertial_uses_mass else 1.0),
        )

    def forces(self, x: Sequence[float], u: Sequence[float]) -> tuple[float, float, float]:
        """Generalised forces A + G + P + F_d (X N, Z N, M N m) of eq. (2.6) in body axes."""
        return self._forces(x, u)[:3]

    def _forces(self, x: Sequence[float], u: Sequence[float]) -> tuple[float, float, float, float, float]:
        """forces(x, u) and the sin and cos of the pitch."""
        try:
            aero, aero_m, geom, inert = self._k
        except AttributeError:  # params are fixed at construction, as the mass matrix is
            aero, aero_m, geom, inert = self._k = self._constants()
        ub, wb, th, q = x[0], x[1], x[2], x[3]
        thrust, mu, de = u[0], u[1] * D2R, u[2] * D2R
        sth, cth = math.sin(th), math.cos(th)
        ua, wa = air_relative_velocity(ub, wb, sth, cth, u)
        vt2 = ua * ua + wa * wa
        half_rho, cx1, cx2, cz1, cz2, cz3, es_cz4 = aero
        qbar = half_rho * vt2
        if vt2 > 0.0:
            cm1, cm2, cm3, es_cm4, l_cmq = aero_m
            a = math.atan2(wa, ua)
            ca, sa, s2a, ch = math.cos(a), math.sin(a), math.sin(2.0 * a), math.cos(0.5 * a)
            xa = qbar * (cx1 * ca * abs(ca) + cx2 * s2a * math.sin(0.5 * a))
            za = qbar * (cz1 * ch * s2a + cz2 * s2a + cz3 * sa * abs(sa) + es_cz4 * de)
            ma = qbar * (cm1 * ch * s2a + cm2 * s2a + cm3 * sa * abs(sa) + es_cm4 * de + l_cmq * q)
        else:
            xa = za = ma = 0.0
        ax, az, neg_az, neg_wb_, wb_, weight, mot_below, mot_fwd = geom
        neg_mz, m_ax, mx, m_az, pitch_fac = inert
        gx = neg_wb_ * sth
        gz = wb_ * cth
        gm = (neg_az * sth - ax * cth) * weight
        cmu, smu = math.cos(mu), math.sin(mu)
        px = 2.0 * thrust * cmu
        pz = -2.0 * thrust * smu
        pm = 2.0 * thrust * (mot_below * cmu + mot_fwd * smu)
        fx = neg_mz * wb * q + m_ax * q * q  # (2.37)
        fz = mx * q * ub + m_az * q * q  # (2.39)
        fm = -(ax * q * ub + az * wb * q) * pitch_fac  # App. D / (2.41); pitch_fac m or 1
        return xa + gx + px + fx, za + gz + pz + fz, ma + gm + pm + fm, sth, cth

    def derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """dx/dt for state x and input u (see module docstring)."""
        fx, fz, fm, sth, cth = self._forces(x, u)
        (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = self._minv
        ub, wb, q = x[0], x[1], x[3]
        return [
            m00 * fx + m01 * fz + m02 * fm,
            m10 * fx + m11 * fz + m12 * fm,
            q,
            m20 * fx + m21 * fz + m22 * fm,
            ub * cth + wb * sth,  # = V cos(gamma), App. D
            ub * sth - wb * cth,
        ]  # = V sin(gamma), App. D

    def specific_force_frd(self, x: Sequence[float], u: Sequence[float]) -> tuple[float, float, float]:
        """What an ideal accelerometer at the centre of volume reads (m/s^2, FRD)."""
        d = self.derivatives(0.0, x, u)
        ub, wb, th, q = x[0], x[1], x[2], x[3]
        sth, cth = math.sin(th), math.cos(th)
        a_track = d[0] * cth - ub * sth * q + d[1] * sth + wb * cth * q
        a_up = d[0] * sth + ub * cth * q - d[1] * cth + wb * sth * q
        g = self.params.gravity_mps2
        f_t, f_d = a_track, -a_up - g
        return cth * f_t - sth * f_d, 0.0, sth * f_t + cth * f_d

    def constrain(self, x: list[float]) -> list[float]:
        """Keep the envelope on or above the ground (h >= 0): no descent through it."""
        return ground_constrain(x)

    def step(self, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
        """One classic RK4 step with u held (plants.common.integrators), then the ground constraint."""
        return self.constrain(rk4_step(self.derivatives, t_s, x, u, dt_s))


class AirshipActuators:
    """Thrust, vectoring and elevator servos: position limits and slew rates (assumed, see
    plants/airship/seed.py). `step(cmd, dt)` moves towards the command and returns the
    applied values; a NaN command holds the last value."""

    def __init__(self, params: AirshipParams = SEED_000, initial: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        p = params
        self.lo = (0.0, p.mu_min_deg, -p.elevator_max_deg)
        self.hi = (p.thrust_max_n, p.mu_max_deg, p.elevator_max_deg)
        self.rate = (p.thrust_rate_nps, p.mu_rate_dps, p.elevator_rate_dps)
        self.value = [min(max(v, lo), hi) for v, lo, hi in zip(initial, self.lo, self.hi)]

    def reset(self, values: Sequence[float]) -> None:
        self.value = [min(max(v, lo), hi) for v, lo, hi in zip(values, self.lo, self.hi)]

    def step(self, cmd: Sequence[float], dt_s: float) -> list[float]:
        # min(max(c, lo), hi) written as the two comparisons max and min make, in their
        # order (the same result for every float, signed zeros included): no calls per axis
        out = self.value
        for i, lo, hi, rate in zip((0, 1, 2), self.lo, self.hi, self.rate):
            c = cmd[i]
            if c != c:
                continue
            if lo > c:
                c = lo
            if hi < c:
                c = hi
            lim = rate * dt_s
            d = c - out[i]
            if -lim > d:
                d = -lim
            if lim < d:
                d = lim
            out[i] += d
        return list(out)


def check_cases(n: int = 200) -> list[tuple]:
    """Random (t, x, u, dt) in and around the flight envelope, on which the compiled step is
    checked against this one (plants/common/kernels.py)."""
    rng = random.Random(1)
    out = []
    for i in range(n):
        x = [rng.uniform(-8.0, 8.0), rng.uniform(-3.0, 3.0), rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5)]
        x += [rng.uniform(-100.0, 100.0), rng.uniform(-0.5, 30.0) if i % 4 else 0.0]
        u = [rng.uniform(0.0, 10.0), rng.uniform(-30.0, 120.0), rng.uniform(-25.0, 25.0)]
        u += [rng.uniform(-5.0, 5.0) if i % 3 else 0.0 for _ in range(4)]
        if i % 10 == 0:
            x[:2] = [0.0, 0.0]
        out.append((0.0, x, u, 0.01))
    return out


def _inv3(a: list[list[float]]) -> list[list[float]]:
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    if det == 0.0:
        raise ValueError("singular mass matrix")
    return [
        [c00 / det, (a02 * a21 - a01 * a22) / det, (a01 * a12 - a02 * a11) / det],
        [c01 / det, (a00 * a22 - a02 * a20) / det, (a02 * a10 - a00 * a12) / det],
        [c02 / det, (a01 * a20 - a00 * a21) / det, (a00 * a11 - a01 * a10) / det],
    ]
