"""Linear models for LQR design, built from each plant's own equations through the shared
trim and linearisation (`autopilot.control.linearize`). This module is part of the
composition root: it may import plants; the autopilot core receives only linear models (autopilot.control.lti)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from autopilot.control.linearize import linearize, trim
from autopilot.control.lti import LinearModel
from autopilot.frames import euler_to_quat
from plants.copter.model import Quadcopter
from plants.copter.seed import QuadcopterParams

QUAD_STATES = (
    "n_m",
    "e_m",
    "d_m",
    "vn_mps",
    "ve_mps",
    "vd_mps",
    "roll_rad",
    "pitch_rad",
    "yaw_rad",
    "p_rads",
    "q_rads",
    "r_rads",
)
QUAD_INPUTS = ("m1_norm", "m2_norm", "m3_norm", "m4_norm")
HOVER_ALT_M = 10.0  # linearise in the air, away from the ground-contact branch


@dataclass(frozen=True)
class HoverModel:
    sys: LinearModel  # 12 states (QUAD_STATES), 4 motor thrust-fraction inputs
    u_trim: np.ndarray
    trim_residual: float


def _euler_rates(roll: float, pitch: float, p: float, q: float, r: float) -> tuple[float, float, float]:
    """Z-Y-X Euler-angle rates from body rates."""
    sr, cr = math.sin(roll), math.cos(roll)
    tp, cp = math.tan(pitch), math.cos(pitch)
    return p + (q * sr + r * cr) * tp, q * cr - r * sr, (q * sr + r * cr) / cp


def quad_controller_dynamics(plant: Quadcopter, speed_of=None):
    """f(t, xc, uc) on the controller's 12 states with instantaneous motors: uc are motor
    commands (or, with speed_of=identity, rotor speeds as the seed's model uses)."""
    speed = speed_of or plant.rotor_speed_command

    def f(t, xc, uc):
        n, e, d, vn, ve, vd, roll, pitch, yaw, p, q, r = xc
        x13 = [n, e, d, vn, ve, vd, *euler_to_quat(roll, pitch, yaw), p, q, r]
        w = [speed(ui) for ui in uc]
        k = plant._rigid_deriv(x13, w, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        return [vn, ve, vd, k[3], k[4], k[5], *_euler_rates(roll, pitch, p, q, r), k[10], k[11], k[12]]

    return f


def quad_hover_model(params: QuadcopterParams) -> HoverModel:
    """Trim the seed 002 quadcopter at level hover and linearise it about that point."""
    plant = Quadcopter(replace(params, motor_tau_s=0.0))
    f = quad_controller_dynamics(plant)
    x0 = [0.0, 0.0, -HOVER_ALT_M] + [0.0] * 9
    tr = trim(f, x0, [0.4] * 4, free_u=(0, 1, 2, 3), bounds_u=([0.0] * 4, [1.0] * 4))
    sys = linearize(f, tr.x, tr.u, QUAD_STATES, QUAD_INPUTS, name="quad_hover")
    return HoverModel(sys, tr.u, tr.residual)
