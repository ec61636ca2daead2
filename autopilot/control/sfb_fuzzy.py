"""Seed 002's SFB-Fuzzy law (§3.2.2): a Takagi-Sugeno fuzzy "position converter" turns the
position error into per-rotor forces r, and state feedback flies u = r - K x (3-121).

The fuzzy block is the seed's: error e = actual - desired in centimetres per axis, seven
Gaussian sets per axis ((3-149)-(3-163), outer sets held at 1 beyond their centres), the
singleton tables 3.4-3.6 with the tilt singletons I5/I10/I15 = H (1/cos D - 1) ((3-164)-(3-172))
and H the per-rotor hover force, defuzzified as the membership-weighted mean of the singletons.

Our choices, where the seed gives nothing:
- K: the seed prints no poles and no K. Ours is a discrete LQR on the same 12-state hover
  linearisation the vehicle's LQR uses (the seed's airframe, inputs the four thrust fractions),
  no integrators (the seed's law has none), Q = the hover LQR's default state weights and
  R = 10 per motor (SFB_Q, SFB_R below).
- The per-rotor forces of the seed's "+" frame become a collective and two torques
  (U1 = sum F, tau_x = L (F4 - F2), tau_y = L (F1 - F3), the signs the digest's §4.3.4 check
  confirms), and those the four thrust fractions through the model's input matrix, so any motor
  layout flies it. Table 3.6's negative F2/F4 entries are read as spin direction (magnitude used).
- The x/y errors are turned into the heading frame (forward, right) first; the seed flies at
  yaw 0, where the two agree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from autopilot.control.lqr import LqrController, design
from autopilot.control.lqr_flight import DEFAULT_Q, HoverLqr
from autopilot.control.lti import LinearModel

# membership centres and widths [cm], order ML-, L-, P-, MP, P+, L+, ML+ ((3-149)-(3-163))
XY_SETS = ((-150.0, 15.0), (-80.0, 10.0), (-40.0, 10.0), (0.0, 10.0), (40.0, 10.0), (80.0, 10.0), (150.0, 15.0))
Z_SETS = ((-90.0, 15.0), (-50.0, 10.0), (-20.0, 10.0), (0.0, 10.0), (20.0, 10.0), (50.0, 10.0), (90.0, 15.0))
TILT_DEG = (15.0, 10.0, 5.0, 0.0, 5.0, 10.0, 15.0)  # Table 3.4/3.5 singleton columns
TILT_SIGN = (-1.0, -1.0, -1.0, 0.0, 1.0, 1.0, 1.0)
Z_LEVELS = (0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4)  # Table 3.6, times H per rotor

SFB_Q = DEFAULT_Q[:12]
SFB_R = (10.0, 10.0, 10.0, 10.0)
# rows of the 12-state model's derivative the fuzzy forces act on: vd, p, q, r
_ROWS = (5, 9, 10, 11)


def memberships(e_cm: float, sets=XY_SETS) -> np.ndarray:
    """The seven Gaussian grades g = exp(-(e - b)^2 / (2 c^2)); the outer two are 1 beyond
    their centres."""
    mu = np.array([math.exp(-((e_cm - b) ** 2) / (2.0 * c * c)) for b, c in sets])
    if e_cm <= sets[0][0]:
        mu[0] = 1.0
    if e_cm >= sets[-1][0]:
        mu[-1] = 1.0
    return mu


def tilt_singleton(deg: float) -> float:
    """Delta F / H for a tilt of `deg`: 1/sin(90 deg - D) - 1 ((3-169)-(3-172))."""
    return 1.0 / math.sin(math.radians(90.0 - deg)) - 1.0


_TILT = np.array([s * tilt_singleton(d) for s, d in zip(TILT_SIGN, TILT_DEG)])


def fuzzy_forces(e_fwd_cm: float, e_right_cm: float, e_down_cm: float, hover_n: float) -> np.ndarray:
    """Per-rotor forces F1..F4 of the seed's "+" frame (1 front, 2 right, 3 rear, 4 left):
    Tables 3.4 + 3.5 + 3.6, each axis the membership-weighted mean of its singletons."""
    mx, my, mz = memberships(e_fwd_cm), memberships(e_right_cm), memberships(e_down_cm, Z_SETS)
    ix = float(mx @ _TILT) / float(mx.sum()) * hover_n
    iy = float(my @ _TILT) / float(my.sum()) * hover_n
    level = float(mz @ np.array(Z_LEVELS)) / float(mz.sum()) * hover_n
    return np.array([level + ix, level + iy, level - ix, level - iy])


class SfbFuzzy:
    """u = r(e) - K x in thrust fractions; `update` has HoverLqr's signature so the copter's law
    switch can fly either. `ctrl.saturated` tells the land detector about the motor limits."""

    def __init__(
        self,
        sys: LinearModel,
        u_trim: Sequence[float],
        u_min: float,
        u_max: float,
        dt: float,
        mass_kg: float,
        arm_m: float,
        ixx: float,
        iyy: float,
        gravity: float = 9.80665,
        Q: Sequence[float] = SFB_Q,
        R: Sequence[float] = SFB_R,
    ) -> None:
        self.design = design(sys, Q, R, dt, ())
        self.ctrl = LqrController(self.design, u_trim, [u_min] * 4, [u_max] * 4)
        self.hover_n = mass_kg * gravity / 4.0
        self.mass, self.arm, self.ixx, self.iyy = mass_kg, arm_m, ixx, iyy
        B = np.asarray(sys.B)[list(_ROWS), :]
        self._B_inv = np.linalg.inv(B)

    def reference(self, e_fwd_m: float, e_right_m: float, e_down_m: float) -> np.ndarray:
        """r as thrust-fraction changes from trim: the fuzzy forces' collective and torques
        mapped through the model's input matrix."""
        F = fuzzy_forces(100.0 * e_fwd_m, 100.0 * e_right_m, 100.0 * e_down_m, self.hover_n)
        d_u1 = float(F.sum()) - 4.0 * self.hover_n
        tau_x = self.arm * (F[3] - F[1])
        tau_y = self.arm * (F[0] - F[2])
        want = np.array([-d_u1 / self.mass, tau_x / self.ixx, tau_y / self.iyy, 0.0])
        return self._B_inv @ want

    def update(self, est, pos_ref, vel_ref, yaw_ref: float, acc_ref=(0.0, 0.0)) -> list[float]:
        x = HoverLqr.error(est, pos_ref, vel_ref, yaw_ref, acc_ref)
        y = est.euler_rad[2]
        e_fwd = x[0] * math.cos(y) + x[1] * math.sin(y)
        e_right = -x[0] * math.sin(y) + x[1] * math.cos(y)
        c = self.ctrl
        u = c.unsaturated(x) + self.reference(e_fwd, e_right, x[2])  # trim + r - K x
        c.saturated = (u < c.u_min) | (u > c.u_max)
        u = np.minimum(np.maximum(u, c.u_min), c.u_max)
        c.last_u = u
        return u.tolist()

    def reset(self) -> None:
        self.ctrl.reset()
