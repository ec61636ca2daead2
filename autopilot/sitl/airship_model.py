"""The seed 000 trim and linear model, computed from the airship plant's own derivatives
through the shared `autopilot.control.linearize` (the seed's App. B `long_trim.m` and App. C
`long_linear.m`, re-derived). Lives at the composition edge because it imports the plant."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from autopilot.control.linearize import TrimResult, linearize, trim
from autopilot.control.lti import LinearModel
from plants.airship.model import CONTROL_INPUTS, INPUT_NAMES, STATE_NAMES, Airship
from plants.airship.seed import SEED_000, TRIM_ALPHA_DEG, TRIM_SPEED_MPS, AirshipParams


@dataclass(frozen=True)
class AirshipTrim:
    x: tuple[float, ...]  # [u, w, theta, q, x_e, h]
    thrust_n: float  # per motor
    mu_deg: float
    elevator_deg: float
    sys: LinearModel  # inputs thrust_n, mu_deg, elevator_deg (per degree, as the seed)

    @property
    def u(self) -> tuple[float, float, float]:
        return (self.thrust_n, self.mu_deg, self.elevator_deg)


def trim_state(
    speed_mps: float = TRIM_SPEED_MPS, alpha_deg: float = TRIM_ALPHA_DEG, gamma_deg: float = 0.0
) -> list[float]:
    """App. B `dec2x`: the state fixed by (V, alpha, gamma), with theta = alpha + gamma."""
    a = math.radians(alpha_deg)
    return [speed_mps * math.cos(a), speed_mps * math.sin(a), a + math.radians(gamma_deg), 0.0, 0.0, 0.0]


def seed_trim(
    params: AirshipParams = SEED_000, speed_mps: float = TRIM_SPEED_MPS, alpha_deg: float = TRIM_ALPHA_DEG
) -> AirshipTrim:
    """Solve u_dot = w_dot = q_dot = 0 for (T, mu, de) at the seed's trim state and linearise
    there. Raises autopilot.control.linearize.TrimError if no trim exists."""
    plant = Airship(params)
    x0 = trim_state(speed_mps, alpha_deg)
    u0 = [params.thrust_max_n / 3.0, 0.0, 0.0] + [0.0] * (len(INPUT_NAMES) - CONTROL_INPUTS)
    r: TrimResult = trim(plant.derivatives, x0, u0, free_u=[0, 1, 2], zero_derivs=[0, 1, 3])
    full = linearize(plant.derivatives, r.x, r.u, STATE_NAMES, INPUT_NAMES, name="airship_trim")
    sys = LinearModel.of(
        full.A,
        np.asarray(full.B)[:, :CONTROL_INPUTS],
        full.C,
        np.asarray(full.D)[:, :CONTROL_INPUTS],
        states=list(STATE_NAMES),
        inputs=list(INPUT_NAMES[:CONTROL_INPUTS]),
        outputs=list(STATE_NAMES),
        name="airship_trim",
    )
    return AirshipTrim(tuple(float(v) for v in r.x), float(r.u[0]), float(r.u[1]), float(r.u[2]), sys)
