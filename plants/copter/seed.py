"""Seed 002 quadcopter (Saraiva, PUC-Rio 2020), parameters from its Table 2.1.

Source: ../shared/seeds/002_7412dd2a819c8046.txt, Table 2.1 (p. 37, L643-660), which takes them
from Aboelenen et al., IJCA 168 (2017). Digest: ../shared/reference/seed-002-quadcopter.md §3.1.

Deviations from the seed, each decided here:
- tau_y sign: the seed prints tau_y = kf*L*(w1^2 + w3^2) (2-22), which makes the plant
  uncontrollable (digest §2.4, §9 item 1). We use tau_y = kf*L*(w1^2 - w3^2).
- psi-dd coupling: the seed prints (Ixx + Iyy)/Izz (2-53); we use the Euler-equation form
  (Ixx - Iyy)/Izz, which is zero here (digest §2.6).
- Rotation matrix: (2-46) has two sign typos; we use the proper Z-Y-X body->NED rotation
  (digest §2.1), held as a quaternion.
- Yaw moment: the seed writes tau_z = km*L*sum(+-w^2) with km in N*m*s^2 (2-23); the L is
  dimensionally odd (digest §2.4). Realistic mode uses tau_z = km*sum(+-w^2);
  `yaw_moment_uses_arm=True` restores the seed's form (needed to reproduce its yaw PID).
- g = 9.8 m/s^2 as in the seed (ArduPilot uses 9.80665), so hover is w = 1717.29 rad/s (C-1).

What the seed omits and we choose (digest §3.1 "not given anywhere"):
- max rotor speed 2600 rad/s: hover thrust is then (1717.3/2600)^2 = 44 % of full thrust,
  thrust/weight 2.29, in the range of ArduPilot's default frame (hover throttle 0.39).
- min rotor speed when armed: spin at 15 % of full thrust (ArduPilot MOT_SPIN_MIN 0.15).
- first-order motor lag tau_m = 0.03 s (small-quad ESC+motor range 0.02-0.05 s).
- translational drag 0.5*rho*CdA*|v|*v with CdA = 0.05 m^2: at 30 deg tilt the terminal
  airspeed is about 15 m/s.
- rotational damping 0.02 N*m*s/rad per axis (keeps free rates bounded; small vs. control).
- ground contact: flat ground at the home altitude; the vehicle rests on it with friction.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class QuadcopterParams:
    """Airframe constants; see the module docstring for where each comes from."""

    mass_kg: float = 1.3  # Table 2.1
    arm_m: float = 0.21  # Table 2.1, L
    ixx_kgm2: float = 0.128  # Table 2.1
    iyy_kgm2: float = 0.128  # Table 2.1
    izz_kgm2: float = 0.256  # Table 2.1
    kf_n_s2: float = 1.08e-6  # Table 2.1, thrust = kf * w^2
    km_nm_s2: float = 1.08e-8  # Table 2.1, reaction torque = km * w^2
    gravity_mps2: float = 9.8  # Table 2.1
    yaw_moment_uses_arm: bool = False  # True: seed's tau_z = km*L*sum (paper form)
    rotor_speed_max_rads: float = 2600.0  # assumed
    spin_min_thrust_frac: float = 0.15  # assumed, ArduPilot MOT_SPIN_MIN
    motor_tau_s: float = 0.03  # assumed; 0 means instantaneous (paper mode)
    drag_cda_m2: float = 0.05  # assumed
    rot_damping_nms: float = 0.02  # assumed
    air_density_kgpm3: float = 1.225  # ISA sea level

    @property
    def hover_rotor_speed_rads(self) -> float:
        """w_eq = sqrt(m g / (4 kf)), seed (3-108)."""
        return (self.mass_kg * self.gravity_mps2 / (4.0 * self.kf_n_s2)) ** 0.5

    @property
    def max_thrust_per_rotor_n(self) -> float:
        return self.kf_n_s2 * self.rotor_speed_max_rads**2

    @property
    def hover_thrust_frac(self) -> float:
        """Fraction of full thrust needed per rotor to hover."""
        return self.mass_kg * self.gravity_mps2 / (4.0 * self.max_thrust_per_rotor_n)


SEED_002 = QuadcopterParams()
