"""Seed 000 airship (Oliveira, UFMG 2020): a 6.5 m neutrally buoyant non-rigid airship,
longitudinal model. Source: ../shared/seeds/000_1a7fbaee8c091dd3.txt, App. A.1 (general
parameters, L679-694), App. A.2 (aerodynamic coefficients, L696-711), App. A.3 (virtual-mass
relations A.1-A.12, L713-751) and App. D (`xdot_long.m`, L846-1005). Digest:
../shared/reference/seed-000-airship-longitudinal.md §2.5, §3.

Deviations from the seed, each decided here:
- Mass and volume are the code's computed values, V = (2/3) pi L b^2 = 9.26573 m^3 and
  m = rho V = 11.35053 kg, not the table's rounded 9.27 m^3 / 11.356 kg; a_z = D/4 = 0.4125 m,
  not the table's 0.413 m. Only the code values reproduce the printed mu trim and A matrix
  (digest §2.5, §9 R12-R13).
- The printed `Za`/`Ma` lines of App. D lost their tails to the page margin (digest §4.3,
  §10 item 1): we use the reconstruction C_Z3 sin(a)|sin a| + C_Z4 de and C_M3 sin(a)|sin a|
  + C_M4 de + L Cm_q q, with pitch damping 0.5 rho V^2 L Cm_q q (no 1/V), the only form that
  reproduces eq. (3.1) and the eigenvalues (digest §2.5, §10 item 2).
- The inertial pitch term is -a_z w q *without* the mass, as App. D prints it; eq. (2.41)
  has the mass, but only the code form gives the printed eigenvalues (digest §10 item 7).
  `pitch_inertial_uses_mass=True` selects eq. (2.41).
- Elevator effectiveness factor 2 (digest §10 item 3), DECIDED: `elevator_surfaces = 2`.
  The seed prints trim de = -2.2535 deg; the equations with C_Z4, C_M4 applied once need
  -4.5071 deg, exactly twice that. The A matrix is blind to the factor, so the printed trim
  de is the only number in the seed that tells which effectiveness the author's code had,
  and it says 2 x C_Z4, 2 x C_M4. We read C_Z4, C_M4 as per-surface coefficients of two
  elevator halves driven together (the same convention as the thrust, 2 T for two motors).
  `elevator_surfaces = 1` gives the literal printed code.
- The seed prints trim T = 4.4464 N; the X force balance needs 4.4664 N (digest §5.2, §10
  item 4). We reproduce 4.4664 and call the printed value a digit swap.
- Angle of attack is atan2(w, u) (the code's atan(W/U) is the same for u > 0 and undefined at
  rest) and the axial force uses cos(a)|cos(a)| instead of cos^2(a), so drag opposes motion
  when the air comes from behind; identical to the seed for |a| < 90 deg.

What the seed omits and we choose (digest §2.5 last point, §11 (c)): actuator limits and rates.
- thrust per motor 0..12 N (trim 4.47 N; 12 N per motor gives a top speed of about 9.8 m/s),
  slew 20 N/s (no reverse thrust: the seed's LQR would ask for it);
- elevator -25..+25 deg at 60 deg/s (a hobby servo on a tail surface);
- vectoring mu -90..+90 deg at 30 deg/s; held at trim unless a parameter frees it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class AirshipParams:
    """Airframe constants; the module docstring says where each comes from."""

    gravity_mps2: float = 9.81  # App. D
    air_density_kgpm3: float = 1.225  # App. D
    fore_semi_length_m: float = 3.13  # App. A.1 a1 ("semi-eixo menor")
    aft_semi_length_m: float = 3.37  # App. A.1 a2 ("semi-eixo maior")
    diameter_m: float = 1.65  # App. A.1 D
    iyy_kgm2: float = 50.29  # App. A.1 (from VALLE 2014)
    cg_below_cv_m: float = 1.65 / 4  # App. D az = D/4 (table: 0.413)
    cg_forward_m: float = 0.0  # App. A.1 a_x
    motors_below_cv_m: float = 1.65 / 2  # App. A.1 / App. D dz = D/2
    motors_forward_m: float = 0.0  # App. A.1 d_x
    # App. A.2 (from SANTOS 2018); dimensional, they multiply 0.5 rho V^2 directly (digest §3.2)
    cx1: float = -0.4054
    cx2: float = 1.0624
    cz1: float = 1.0624
    cz2: float = -1.3380
    cz3: float = -5.5606
    cz4: float = -0.2896
    cm1: float = -4.6638
    cm2: float = -7.1851
    cm3: float = -21.4411
    cm4: float = -1.5549
    cmq: float = -0.259
    elevator_surfaces: int = 2  # decided, see module docstring
    pitch_inertial_uses_mass: bool = False  # False = App. D as printed
    # assumed actuator envelope (the seed has none)
    thrust_max_n: float = 12.0
    thrust_rate_nps: float = 20.0
    elevator_max_deg: float = 25.0
    elevator_rate_dps: float = 60.0
    mu_min_deg: float = -90.0
    mu_max_deg: float = 90.0
    mu_rate_dps: float = 30.0

    # -- derived, App. A.3 ---------------------------------------------------------------------
    @property
    def length_m(self) -> float:
        return self.fore_semi_length_m + self.aft_semi_length_m

    @property
    def volume_m3(self) -> float:
        """(2/3) pi L b^2 with b = D/2, App. D."""
        return (2.0 / 3.0) * math.pi * self.length_m * (self.diameter_m / 2.0) ** 2

    @property
    def mass_kg(self) -> float:
        """m = rho V: weight equals buoyancy (App. A.1, App. D)."""
        return self.air_density_kgpm3 * self.volume_m3

    def lamb_factors(self) -> tuple[float, float, float]:
        """(k1, k2, k3) of the equivalent prolate spheroid, eqs. (A.1)-(A.7)."""
        a = self.length_m / 2.0
        b = self.diameter_m / 2.0
        e = math.sqrt(1.0 - (b / a) ** 2)
        ln = math.log((1.0 + e) / (1.0 - e))
        a0 = 2.0 * ((1.0 - e * e) / e**3) * (0.5 * ln - e)
        b0 = 1.0 / e**2 - ((1.0 - e * e) / (2.0 * e**3)) * ln
        k1 = a0 / (2.0 - a0)
        k2 = b0 / (2.0 - b0)
        k3 = (e**4 * (b0 - a0)) / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (b0 - a0)))
        return k1, k2, k3

    def virtual_masses(self) -> tuple[float, float, float]:
        """(m_x, m_z, J_y), eqs. (A.8)-(A.12)."""
        k1, k2, k3 = self.lamb_factors()
        m_air = self.air_density_kgpm3 * self.volume_m3
        iy_air = m_air * (self.length_m**2 + self.diameter_m**2) / 20.0
        return self.mass_kg + k1 * m_air, self.mass_kg + k2 * m_air, self.iyy_kgm2 + k3 * iy_air


SEED_000 = AirshipParams()

# The seed's trim condition (§3.1.1; App. B dec2x): V = 6 m/s, alpha = theta = 1 deg, gamma = 0.
TRIM_SPEED_MPS = 6.0
TRIM_ALPHA_DEG = 1.0
