"""Seed 001 DORA robotic airship (Burlamarqui Filho & Menegaldo, CONEM 2010), parameter set.

Source: ../shared/seeds/001_148e1e09b9168d87.txt (digest ../shared/reference/seed-001-dora-hover.md).
The seed gives only the geometry (§2.1, L36: length 7.6 m, volume 16.5 m^3, envelope 10 kg,
four tail fins), the thruster spacing (§2.3.4, L127: d12 = 1000 mm) and the sensor models (§5).
It gives no mass, inertia, density, coefficients or thrust data (digest §10 item 23), so the rest
is scaled from seed 000's airship (../shared/seeds/000_1a7fbaee8c091dd3.txt App. A; digest
../shared/reference/seed-000-airship-longitudinal.md §3), a 6.5 m, 9.2657 m^3 hull of the same
Gomes (1990) family. Every scaled value states its rule beside it.

Scaling rules (each an assumption of ours, not seed data):
- Volume ratio k_v = V_dora / V_000 = 16.5 / 9.265735 = 1.78075 (seed 000 code volume, digest R12).
- Forces: the seed 000 coefficients are dimensional (m^2 for forces, m^3 for moments; seed 000
  digest §3.2) and multiply 1/2 rho V_a^2 directly. Seed 001 Eq.8 scales forces by V^(2/3), so
  force coefficients x k_v^(2/3) = 1.46916.
- Moments: seed 001 Eq.8 prints V^(1/3) for the moment reference, which is not a moment (digest
  §10 item 6); we use the dimensionally correct V^1: moment coefficients x k_v = 1.78075.
- Lateral = longitudinal by symmetry: DORA has four tail fins (cruciform), so the hull and fin
  set look the same in the XY plane as in the XZ plane. The side force Y(beta) takes seed 000's
  Z(alpha) coefficients (v <-> w, Y <-> Z) and the yaw moment N(beta) takes minus the pitch
  moment M(alpha) (rotating the body by 90 deg about x maps pitch onto minus yaw). The yaw
  damping takes seed 000's Cm_q in its printed form 1/2 rho V^2 * L * Cm_q * r (digest §2.5:
  the only form that reproduces the seed 000 A matrix), with Cm_q x k_v^(2/3) and L = 7.6 m.
- Mass: neutral buoyancy, m = rho V as seed 000 sets it (App. A.1: m = rho*Vol) = 20.21 kg.
  Consistency check: envelope 10 kg (seed 001 §2.1) + helium 16.5 * 0.1664 = 2.75 kg leaves
  7.46 kg for the gondola, motors and payload (digest §3 [derived] helper values).
- Yaw inertia: seed 000's Iy = 50.29 kg m^2 is 1.9704 times the solid-spheroid value
  m (L^2 + D^2) / 20 = 25.523 kg m^2 of its hull; DORA takes the same factor on its own spheroid
  (L = 7.6 m, D_eq = 2.036 m): Iz = 123.27 kg m^2.
- Added mass: seed 000's Lamb-factor relations (App. A.3, A.1-A.12) on the prolate spheroid of
  the same length and volume (D_eq = sqrt(6 V / (pi L)) = 2.036 m). Seed 001 models no added
  mass (digest §2.3); we keep it (switch `added_mass` off for the seed's literal M = diag(m, m, Iz)).
  The spheroid is thinner than the stated 3 m (2.6 m in the abstract) because 16.5 m^3 is too
  small for those dimensions (digest §10 item 2); we trust the volume.
- Air density 1.225 kg/m^3 (ISA sea level, as seed 000 App. D).
- Thrusters: seed 001 gives no limits (digest §2.6). Each of T1, T2 gives at most 10 N either
  way (reversible propellers assumed). Seed 000 trims at 4.47 N per motor at 6 m/s; DORA's drag at
  6 m/s is 13.1 N, so 2 x 10 N reaches about 7.4 m/s airspeed, enough margin over the 4 m/s
  scenario wind.
- Yaw moment: (T1 - T2) * d12 / 2 with T1 left, T2 right (seed Eq.12-13 prints (T1 + T2) * d12,
  which cannot yaw the ship and leaves the linearisation at rank 4; digest §2.6, §4.3).
- T3 (altitude, seed §2.1): +-15 N vertical (assumed). The seed assumes an unmodelled altitude
  loop (§2.3.5); our one-axis model is (m + k2 m_air) dw/dt = T3 - (W - B) - 1/2 rho Cz A |w| w
  with the heave added mass of the spheroid, the seed 000 lift-slope coefficient magnitude at
  90 deg incidence as the broadside drag area, and weight equal to buoyancy.
- Munk moment: with added mass in the model, its yaw moment -(m22 - m11) u_a v_a (Fossen's
  C_A term) is kept; seed 000 has none and does not say whether its C_M carry it (seed 000
  digest §10 item 23). It halves the weathercock stiffness the seed 000 coefficients give, and
  without it 1 m of thruster spacing cannot turn the nose 2 deg out of a 4 m/s wind.
- Low-speed damping: the seed 000 aerodynamics vanish with airspeed, so at rest nothing damps
  yaw or sway. We add small linear terms (assumed): 0.5 N s/m on u and v and 2 N m s/rad on r,
  a few percent of the aerodynamic damping at 4 m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

RHO_KGPM3 = 1.225  # ISA, seed 000 App. D
V000_M3 = (2.0 / 3.0) * math.pi * 6.5 * 0.825**2  # seed 000 code volume, 9.265735 m^3
M000_KG = RHO_KGPM3 * V000_M3  # seed 000 m = rho*Vol, 11.35053 kg
IY000_KGM2 = 50.29  # seed 000 App. A.1 (from Valle 2014)
IYAR000_KGM2 = M000_KG * (6.5**2 + 1.65**2) / 20.0  # seed 000 (A.9), 25.523 kg m^2

# Seed 000 App. A.2 (from Santos 2018), copied exactly
CX1, CX2 = -0.4054, 1.0624
CZ1, CZ2, CZ3 = 1.0624, -1.3380, -5.5606
CM1, CM2, CM3 = -4.6638, -7.1851, -21.4411
CMQ = -0.259

LENGTH_M = 7.6  # seed 001 §2.1 L36 (also abstract L18)
VOLUME_M3 = 16.5  # seed 001 §2.1 L36
ENVELOPE_KG = 10.0  # seed 001 §2.1 L36, "peso de 10 kg" (without helium)
D12_M = 1.0  # seed 001 §2.3.4 L127, 1000 mm between T1 and T2
HOVER_ALT_M = 10.0  # seed 001 §6 L297

K_V = VOLUME_M3 / V000_M3
K_F = K_V ** (2.0 / 3.0)
K_M = K_V


def lamb_factors(length_m: float, diameter_m: float) -> tuple[float, float, float]:
    """(k1, k2, k3) of a prolate spheroid, seed 000 App. A.3 (A.1)-(A.7)."""
    a, b = length_m / 2.0, diameter_m / 2.0
    e = math.sqrt(1.0 - (b / a) ** 2)
    lg = math.log((1 + e) / (1 - e))
    a0 = 2.0 * ((1 - e**2) / e**3) * (0.5 * lg - e)
    b0 = 1.0 / e**2 - ((1 - e**2) / (2 * e**3)) * lg
    k1 = a0 / (2 - a0)
    k2 = b0 / (2 - b0)
    k3 = (e**4 * (b0 - a0)) / ((2 - e**2) * (2 * e**2 - (2 - e**2) * (b0 - a0)))
    return k1, k2, k3


D_EQ_M = math.sqrt(6.0 * VOLUME_M3 / (math.pi * LENGTH_M))  # spheroid of 7.6 m and 16.5 m^3
MASS_KG = RHO_KGPM3 * VOLUME_M3  # neutral buoyancy, 20.2125 kg
_IAR = MASS_KG * (LENGTH_M**2 + D_EQ_M**2) / 20.0  # solid-spheroid yaw inertia
IZ_KGM2 = IY000_KGM2 / IYAR000_KGM2 * _IAR  # 123.27 kg m^2
_K1, _K2, _K3 = lamb_factors(LENGTH_M, D_EQ_M)


@dataclass(frozen=True)
class DoraParams:
    """DORA constants; the module docstring says where each one comes from."""

    length_m: float = LENGTH_M
    volume_m3: float = VOLUME_M3
    mass_kg: float = MASS_KG
    iz_kgm2: float = IZ_KGM2
    rho_kgpm3: float = RHO_KGPM3
    d12_m: float = D12_M
    added_mass: bool = True
    munk_moment: bool = True  # added-mass yaw moment -(m22 - m11) u_a v_a
    seed_yaw_sum: bool = False  # True: the seed's printed (T1 + T2) d12 (Eq.13)
    # Lamb factors of the equivalent spheroid: surge, sway/heave, yaw/pitch
    k1: float = _K1
    k2: float = _K2
    k3: float = _K3
    # dimensional aerodynamic coefficients (seed 000 App. A.2 scaled, see docstring)
    cx1_m2: float = CX1 * K_F
    cx2_m2: float = CX2 * K_F
    cy1_m2: float = CZ1 * K_F
    cy2_m2: float = CZ2 * K_F
    cy3_m2: float = CZ3 * K_F
    cn1_m3: float = -CM1 * K_M
    cn2_m3: float = -CM2 * K_M
    cn3_m3: float = -CM3 * K_M
    cnr_m2s: float = CMQ * K_F
    # low-speed linear damping (assumed)
    lin_damp_uv_nspm: float = 0.5
    lin_damp_r_nmsprad: float = 2.0
    # thrusters (assumed limits)
    thrust_max_n: float = 10.0
    thrust_min_n: float = -10.0
    t3_max_n: float = 15.0
    heave_cda_m2: float = abs(CZ3) * K_F  # broadside drag area for the altitude axis
    gravity_mps2: float = 9.81  # seed 000 App. D
    heaviness_kg: float = 0.0  # weight minus buoyancy (neutral, seed 000 App. A.1)

    @property
    def m11_kg(self) -> float:
        return self.mass_kg * (1.0 + self.k1) if self.added_mass else self.mass_kg

    @property
    def m22_kg(self) -> float:
        return self.mass_kg * (1.0 + self.k2) if self.added_mass else self.mass_kg

    @property
    def m33_kgm2(self) -> float:
        if not self.added_mass:
            return self.iz_kgm2
        return self.iz_kgm2 + self.k3 * self.mass_kg * (self.length_m**2 + D_EQ_M**2) / 20.0


SEED_001 = DoraParams()
# The seed's literal reduced mass matrix M = diag(m, m, Iz) (Eq.4): no added mass.
SEED_001_LITERAL_MASS = DoraParams(added_mass=False)
