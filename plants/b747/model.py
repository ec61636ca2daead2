"""Seed 003 Boeing 747 lateral-directional plant: the seed's linear model plus the kinematics
and surfaces it omits.

State x (9): lateral velocity v (m/s), roll rate p, yaw rate r (rad/s), roll angle phi,
heading psi (rad), position north/east (m) relative to the start, aileron and rudder
deflections (rad). Inputs u (7): aileron and rudder commands (rad), the gust of Eq.39
[v_g (m/s), p_g, r_g (rad/s)], and the wind north/east (m/s), which only moves the ground track.

- [v, p, r, phi]: xdot = A x + B delta + B' gust (seed Eq.19/39), A, B, B' from
  plants/b747/seed.py (published or consistent form).
- psi: psidot = r, the small-perturbation kinematics at theta0 = phi0 = 0 (seed Eq.16/17
  give p = phidot; the same linearisation gives r = psidot). The seed has no heading state.
- ground track at u0: north = u0 cos psi - v sin psi + wind_n, east = u0 sin psi + v cos psi
  + wind_e. Altitude and airspeed are the flight condition's, held (the model has no
  longitudinal states).
- each surface: a first-order servo (tau) towards the command clipped to its travel, its
  speed clipped to the rate limit. The seed has none of these (digest §9.11).

Pure: no RNG, clock or I/O.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from autopilot.frames import wrap_pi
from plants.b747.seed import SEED_003, B747Params, lateral_matrices
from plants.common.compiled import uniform_cases
from plants.common.integrators import rk4_step

STATE_NAMES = ("v_mps", "p_rads", "r_rads", "phi_rad", "psi_rad", "pn_m", "pe_m", "da_rad", "dr_rad")
INPUT_NAMES = ("da_cmd_rad", "dr_cmd_rad", "gust_v_mps", "gust_p_rads", "gust_r_rads", "wind_n_mps", "wind_e_mps")


def _clip(v: float, lim: float) -> float:
    if v > lim:
        return lim
    if v < -lim:
        return -lim
    return v


# where the compiled step is checked: states and inputs in STATE_NAMES / INPUT_NAMES order
CHECK_X_BOX = ((-5.0, 5.0), (-0.3, 0.3), (-0.3, 0.3), (-0.8, 0.8), (-3.2, 3.2), (-1e4, 1e4), (-1e4, 1e4))
CHECK_X_BOX += ((-0.4, 0.4), (-0.4, 0.4))
CHECK_U_BOX = ((-0.6, 0.6), (-0.6, 0.6), (-3.0, 3.0), (-0.05, 0.05), (-0.05, 0.05), (-10.0, 10.0), (-10.0, 10.0))


def check_cases() -> list[tuple]:
    """Random (t, x, u, dt) around the flight envelope, on which the compiled step is checked
    against this one (plants/common/kernels.py)."""
    return uniform_cases(CHECK_X_BOX, CHECK_U_BOX)


class B747Lateral:
    """Truth physics of the seed 003 airframe; `params.form` selects the model form."""

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, params: B747Params = SEED_003) -> None:
        self.params = params
        self.A, self.B, self.Bg = lateral_matrices(params)
        # each row of [A B Bg] as one tuple of 9, for derivatives' unrolled products
        self._rows = [(*self.A[i], *self.B[i], *self.Bg[i]) for i in range(4)]

    def initial_state(self, heading_rad: float = 0.0) -> list[float]:
        """Trimmed cruise, wings level, at the origin, on the given heading."""
        return [0.0, 0.0, 0.0, 0.0, heading_rad, 0.0, 0.0, 0.0, 0.0]

    def derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """dx/dt for state x and input u (see module docstring)."""
        p = self.params
        v, pr, r, phi, psi, _pn, _pe, da, dr = x
        da_c, dr_c, gv, gp, gr, wn, we = u
        # A x + B d + Bg g row by row, each sum in the order a0 v + a1 p + ... + g2 r_g
        out = [
            a0 * v + a1 * pr + a2 * r + a3 * phi + b0 * da + b1 * dr + g0 * gv + g1 * gp + g2 * gr
            for a0, a1, a2, a3, b0, b1, g0, g1, g2 in self._rows
        ]
        u0 = p.u0_mps
        c, s = math.cos(psi), math.sin(psi)
        tau = p.servo_tau_s
        dda = (_clip(da_c, p.aileron_max_rad) - da) / tau
        ddr = (_clip(dr_c, p.rudder_max_rad) - dr) / tau
        out += (
            r,
            u0 * c - v * s + wn,
            u0 * s + v * c + we,
            _clip(dda, p.aileron_rate_rads),
            _clip(ddr, p.rudder_rate_rads),
        )
        return out

    def constrain(self, x: list[float]) -> list[float]:
        """Keep the surfaces inside their travel (RK4 may step a hair past) and psi in [-pi, pi)."""
        p = self.params
        x[7] = _clip(x[7], p.aileron_max_rad)
        x[8] = _clip(x[8], p.rudder_max_rad)
        x[4] = wrap_pi(x[4])
        return x

    def step(self, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
        """One classic RK4 step with u held (plants.common.integrators), then `constrain`."""
        return self.constrain(rk4_step(self.derivatives, t_s, x, u, dt_s))

    def airspeed_mps(self, x: Sequence[float], u: Sequence[float]) -> float:
        """True airspeed: u0 along the body axis and the air-relative lateral velocity."""
        return math.hypot(self.params.u0_mps, x[0] - u[2])

    def sideslip_rad(self, x: Sequence[float], u: Sequence[float]) -> float:
        """Air-relative sideslip angle, what a vane reads."""
        return math.atan2(x[0] - u[2], self.params.u0_mps)

    def ground_velocity_ne(self, x: Sequence[float], u: Sequence[float]) -> tuple[float, float]:
        d = self.derivatives(0.0, x, u)
        return d[5], d[6]
