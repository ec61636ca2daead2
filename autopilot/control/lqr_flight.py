"""Full-state LQR flight about hover: the estimate's 12 states (NED position and velocity,
Euler angles, body rates) and three position integrators to four motor thrust fractions.
Designed from a linear model (autopilot.control.lti) of the plant's own linearisation (built
by the composition root)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from autopilot.control.lqr import LqrController, LqrDesign, design
from autopilot.frames import wrap_pi

if TYPE_CHECKING:
    from autopilot.control.lti import LinearModel

INTEGRATED = (0, 1, 2)  # n, e, d position errors
# the position error the law sees is limited, as the PID cascade limits speed: a far target
# must not ask for a lean beyond what the linear model describes
MAX_HORIZ_ERR_M = 3.0
MAX_VERT_ERR_M = 2.0
GRAVITY = 9.80665

# Weights in the order of the states then the integrators (Bryson's rule: 1 / acceptable error^2)
# Tuned on 5 m and 20 m GUIDED steps: overshoot 7.6 % and 0 % on truth (bench/step_responses.py).
DEFAULT_Q = (1.0, 1.0, 4.0, 2.0, 2.0, 1.0, 10.0, 10.0, 25.0, 0.25, 0.25, 1.0, 0.2, 0.2, 0.5)
DEFAULT_R = (10.0, 10.0, 10.0, 10.0)


class HoverLqr:
    def __init__(
        self,
        sys: LinearModel,
        u_trim: Sequence[float],
        u_min: float,
        u_max: float,
        dt: float,
        Q: Sequence[float] = DEFAULT_Q,
        R: Sequence[float] = DEFAULT_R,
    ) -> None:
        self.sys = sys
        self.dt = dt
        self.design: LqrDesign = design(sys, Q, R, dt, INTEGRATED)
        self.ctrl = LqrController(self.design, u_trim, [u_min] * 4, [u_max] * 4)
        self.last_u = np.asarray(u_trim, dtype=float)

    def redesign(self, Q: Sequence[float], R: Sequence[float]) -> LqrDesign:
        """New gains from new weights; raises LqrDesignError and keeps the old ones on failure."""
        d = design(self.sys, Q, R, self.dt, INTEGRATED)
        self.design = d
        self.ctrl.set_design(d)
        return d

    @staticmethod
    def error(est, pos_ref, vel_ref, yaw_ref: float, acc_ref=(0.0, 0.0)) -> np.ndarray:
        """x - x_ref. The reference lean is the one the reference acceleration needs, so a
        moving target is tracked without waiting for an error (feed-forward)."""
        p, v = est.pos_ned_m, est.vel_ned_mps
        en, ee, ed = p[0] - pos_ref[0], p[1] - pos_ref[1], p[2] - pos_ref[2]
        h = math.hypot(en, ee)
        if h > MAX_HORIZ_ERR_M:
            en, ee = en * MAX_HORIZ_ERR_M / h, ee * MAX_HORIZ_ERR_M / h
        ed = max(-MAX_VERT_ERR_M, min(MAX_VERT_ERR_M, ed))
        r, pt, y = est.euler_rad
        w = est.rates_frd_rads
        cy, sy = math.cos(y), math.sin(y)
        a_fwd = acc_ref[0] * cy + acc_ref[1] * sy
        a_right = -acc_ref[0] * sy + acc_ref[1] * cy
        pitch_ref = math.atan(-a_fwd / GRAVITY)
        roll_ref = math.atan(a_right * math.cos(pitch_ref) / GRAVITY)
        return np.array(
            [
                en,
                ee,
                ed,
                v[0] - vel_ref[0],
                v[1] - vel_ref[1],
                v[2] - vel_ref[2],
                r - roll_ref,
                pt - pitch_ref,
                wrap_pi(y - yaw_ref),
                w[0],
                w[1],
                w[2],
            ]
        )

    def update(self, est, pos_ref, vel_ref, yaw_ref: float, acc_ref=(0.0, 0.0)) -> list[float]:
        e = self.error(est, pos_ref, vel_ref, yaw_ref, acc_ref)
        u = self.ctrl.update(e, e[list(INTEGRATED)])
        self.last_u = u
        return u.tolist()

    def seed(self, est, pos_ref, vel_ref, yaw_ref: float, u_now: Sequence[float], acc_ref=(0.0, 0.0)) -> None:
        """Bumpless entry: integrators set so the first output equals u_now."""
        self.ctrl.seed(self.error(est, pos_ref, vel_ref, yaw_ref, acc_ref), u_now)

    def reset(self) -> None:
        self.ctrl.reset()
