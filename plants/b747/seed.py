"""Seed 003 Boeing 747 lateral-directional data (Oliveira et al., USP PME3381, 2020).

Source: ../shared/seeds/003_55bef56ad58eb78b.txt, Tab.3 (L932-944) flight condition and
airframe, Tab.5 (L953-956) lateral coefficients per rad, Tab.6/7 (L960-969) dimensional
derivatives, Eq.19/21 (L348) the state space; the code appendix (App. I, L1162-1225) gives the
imperial originals. Digest: ../shared/reference/seed-003-b747-lateral.md §2.4, §2.6, §3.

Deviations and errata, each decided here:
- B(3,2) = Mz_dr/Iz = -0.0659543: the seed prints "-0,666" in Eq.21/Eq.41 (a misprint; App. F
  L1061 and App. D confirm -0.0659543, and only that value reproduces the gains, digest §9.3).
  We never use a printed matrix: every entry is computed from the parameters below.
- Tab.6 writes Mz_p = Q S b^2 Cnp / u0 without the factor 2; the code and the numbers use
  2 u0 (digest §9.4), as we do.
- Mass: the code's 636600 * 0.453592 kg (288756.667 kg); Tab.3 prints 288756.90 (the exact
  lb->kg factor). The difference is below every printed digit (digest §3.1).
- Ixz = 0 "por efeitos de simplificacao" (Tab.3), kept.
- Model form: the seed's numeric A is dimensionally hybrid (digest §2.6): row 1 is in
  sideslip scaling (A13 = -u0/u0 = -1, A14 = g/u0) while B(1,2) and rows 2-3 are per m/s of
  lateral velocity. `form="published"` (the default) keeps it, so the seed's numbers are
  reproduced; `form="consistent"` uses the v-form Eq.19 literally (A13 = Fy_r/m - u0,
  A14 = g cos(theta0)), whose Dutch roll is unstable (+0.0615 +- 0.3984i, digest §2.6).
- Flight condition: rho = 0.3639 kg/m^3 is the ISA density at 11 000 m (the seed calls it sea
  level; its code comment says 40 000 ft, digest §9.1). We fly at 11 000 m MSL, where that
  density holds; u0 = 85.75 m/s is taken as the true airspeed.

What the seed omits and we choose (digest §3.5, §9.11: no travel, rate or actuator dynamics):
- aileron travel +-20 deg, rate 40 deg/s; rudder travel +-25 deg, rate 40 deg/s (transport
  hydraulic surfaces are of this order; the 747's rudder authority is limited further at
  speed, which we do not model); first-order servo lag 0.05 s inside the rate limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

LB_TO_KG = 0.453592  # App. I code factor
FT2_TO_M2 = 0.092903
FT_TO_M = 0.3048
SLUGFT2_TO_KGM2 = 1.35581795


@dataclass(frozen=True)
class B747Params:
    """Flight condition, airframe and lateral coefficients; see the module docstring."""

    # flight condition, Tab.3
    rho_kgpm3: float = 0.3639  # "3,639e-1"
    u0_mps: float = 85.75
    gravity_mps2: float = 9.81  # implied by m*g in Tab.3; code g = 9.81
    theta0_rad: float = 0.0  # code L1215
    alt_msl_m: float = 11000.0  # assumed: ISA altitude of rho (see above)
    # airframe, App. I imperial originals (Tab.3 prints the SI values)
    mass_kg: float = 636600 * LB_TO_KG
    wing_area_m2: float = 5500 * FT2_TO_M2
    span_m: float = 195.68 * FT_TO_M
    chord_m: float = 27.31 * FT_TO_M
    ix_kgm2: float = 18.2e6 * SLUGFT2_TO_KGM2
    iy_kgm2: float = 33.1e6 * SLUGFT2_TO_KGM2
    iz_kgm2: float = 49.7e6 * SLUGFT2_TO_KGM2
    # lateral coefficients per rad, Tab.5
    cyb: float = -0.96
    cyp: float = 0.0  # absent from Tab.5; code cyp = 0
    cyr: float = 0.0  # absent from Tab.5; code cyr = 0
    clb: float = -0.221
    cnb: float = 0.150
    clp: float = -0.45
    cnp: float = -0.121
    clr: float = 0.101
    cnr: float = -0.30
    clda: float = 0.0461
    cnda: float = 0.0064
    cyda: float = 0.0  # not listed; B(1,1) = 0
    cydr: float = 0.175
    cldr: float = 0.007
    cndr: float = -0.109
    # assumed surfaces (the seed has none)
    aileron_max_rad: float = math.radians(20.0)
    rudder_max_rad: float = math.radians(25.0)
    aileron_rate_rads: float = math.radians(40.0)
    rudder_rate_rads: float = math.radians(40.0)
    servo_tau_s: float = 0.05
    form: str = "published"  # or "consistent", see module docstring

    def __post_init__(self) -> None:
        if self.form not in ("published", "consistent"):
            raise ValueError(f"form must be 'published' or 'consistent', got {self.form!r}")

    @property
    def qbar_pa(self) -> float:
        """Dynamic pressure 1/2 rho u0^2 (Tab.3: 1337,9 N/m^2)."""
        return 0.5 * self.rho_kgpm3 * self.u0_mps**2


@dataclass(frozen=True)
class Derivatives:
    """Dimensional derivatives of Tab.6/7 (SI: N, N*m per m/s, rad/s or rad)."""

    fy_v: float
    fy_p: float
    fy_r: float
    mx_v: float
    mx_p: float
    mx_r: float
    mz_v: float
    mz_p: float
    mz_r: float
    fy_da: float
    fy_dr: float
    mx_da: float
    mx_dr: float
    mz_da: float
    mz_dr: float


def dimensional_derivatives(p: B747Params) -> Derivatives:
    """Tab.6/7 formulas (with the factor 2 in Mz_p that Tab.6 omits)."""
    q, s, b, u0 = p.qbar_pa, p.wing_area_m2, p.span_m, p.u0_mps
    return Derivatives(
        fy_v=q * s * p.cyb / u0,
        fy_p=q * s * b * p.cyp / (2 * u0),
        fy_r=q * s * b * p.cyr / (2 * u0),
        mx_v=q * s * b * p.clb / u0,
        mx_p=q * s * b * b * p.clp / (2 * u0),
        mx_r=q * s * b * b * p.clr / (2 * u0),
        mz_v=q * s * b * p.cnb / u0,
        mz_p=q * s * b * b * p.cnp / (2 * u0),
        mz_r=q * s * b * b * p.cnr / (2 * u0),
        fy_da=q * s * p.cyda,
        fy_dr=q * s * p.cydr,
        mx_da=q * s * b * p.clda,
        mx_dr=q * s * b * p.cldr,
        mz_da=q * s * b * p.cnda,
        mz_dr=q * s * b * p.cndr,
    )


def lateral_matrices(p: B747Params) -> tuple[list[list[float]], list[list[float]], list[list[float]]]:
    """A (4x4), B (4x2) and the gust matrix B' (4x3) of Eq.19 / Eq.40 for states
    [v, p, r, phi], inputs [da, dr] and gusts [v_g, p_g, r_g], in the chosen form."""
    d = dimensional_derivatives(p)
    m, ix, iz, u0, g = p.mass_kg, p.ix_kgm2, p.iz_kgm2, p.u0_mps, p.gravity_mps2
    if p.form == "published":
        a13 = d.fy_r / m - u0 / u0  # code L1219: the seed's beta-row scaling
        a14 = g * math.cos(p.theta0_rad) / u0
    else:
        a13 = d.fy_r / m - u0  # Eq.19 as written (v-form)
        a14 = g * math.cos(p.theta0_rad)
    A = [
        [d.fy_v / m, d.fy_p / m, a13, a14],
        [d.mx_v / ix, d.mx_p / ix, d.mx_r / ix, 0.0],
        [d.mz_v / iz, d.mz_p / iz, d.mz_r / iz, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ]
    B = [[d.fy_da / m, d.fy_dr / m], [d.mx_da / ix, d.mx_dr / ix], [d.mz_da / iz, d.mz_dr / iz], [0.0, 0.0]]
    # Eq.40: the gust enters through the air-relative velocities, so B' = -A(:, 1:3) except the
    # kinematic -u0 r term of row 1 (B'(1,3) = 0). The code's E (L1224) has other signs in
    # row 2; we follow Eq.40/41, which is what the physics gives.
    Bg = [
        [-d.fy_v / m, -d.fy_p / m, 0.0],
        [-d.mx_v / ix, -d.mx_p / ix, -d.mx_r / ix],
        [-d.mz_v / iz, -d.mz_p / iz, -d.mz_r / iz],
        [0.0, 0.0, 0.0],
    ]
    return A, B, Bg


SEED_003 = B747Params()
SEED_003_CONSISTENT = B747Params(form="consistent")


# -- the seed's printed results (what the reproductions compare against) --------------------
# Design targets, §5.2 (L558-577): roll -0.8, Dutch roll wn = 0.5 rad/s zeta = 0.7, spiral -0.0346
SEED_POLES_ROLL = -0.8
SEED_POLES_DUTCH_WN = 0.5
SEED_POLES_DUTCH_ZETA = 0.7
SEED_POLES_SPIRAL = -0.0346
# Eq.44 (L571), Scilab ppol; columns [v, p, r, phi], rows [da, dr]
SEED_K_PP = ((0.4801967, 7.1693373, 3.8188348, 0.4540873), (2.73062155, 1.1818542, 7.8766759, 1.339517))
# Eq.49 (L598), Q = I4, "P" = 10 I2, printed to 4 decimals
SEED_K_LQR = ((0.0116, 1.1632, 0.1981, 0.3524), (0.2681, 0.1287, -1.1944, 0.0886))
# Eq.50 (L628-637), observer poles 2x the controller's, y = [v, r]
SEED_KO_PP = ((-7.4291273, 21.348303), (3.1576034, -9.6719054), (-3.4444517, 10.150103), (9.4094271, -25.7155663))
# Eq.53 (L651), Qo = diag(30, 60, 1, 30), Po = 80 I2 (Eq.51-52)
SEED_KO_LQR = ((0.9812, -0.050), (0.2624, -0.0410), (-0.050, 0.0632), (2.3695, 0.1052))
SEED_OBS_Q = (30.0, 60.0, 1.0, 30.0)
SEED_OBS_R = 80.0
# Eq.30 (L389), ascending powers of s
SEED_CHARPOLY_ASC = (0.0000237, 0.0013412, 0.0273880, 0.3482239, 1.0)
# §4.7 (L393-395)
SEED_OPEN_LOOP_POLES = (-0.02915, -0.26187, complex(-0.028597, 0.04785), complex(-0.028597, -0.04785))
# Table 2 (L617-624): state -> (overshoot PP, overshoot LQR, settling PP s, settling LQR s)
SEED_TABLE2 = {
    "v": (0.46, 0.025, 45.0, 25.0),
    "p": (0.043, 0.009, 50.0, 60.0),
    "r": (0.016, 0.044, 50.0, 30.0),
    "phi": (0.134, 0.044, 115.0, 65.0),
}
# The seed states no initial condition for Table 2; x0 = [1, 0, 0, 0] reproduces it (digest §6)
SEED_TABLE2_X0 = (1.0, 0.0, 0.0, 0.0)
