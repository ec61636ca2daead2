"""Rotor layout shared by the plant (truth physics) and the mixer (autopilot).

Body frame is FRD (x forward, y right, z down). A rotor at (x, y) pushing along -z makes
roll torque -y*T and pitch torque +x*T; `yaw_sign` is the sign of its reaction torque.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Rotor:
    x_m: float
    y_m: float
    yaw_sign: float


@dataclass(frozen=True)
class RotorLayout:
    name: str
    rotors: tuple[Rotor, ...]

    def roll_factors(self) -> tuple[float, ...]:
        """Per-motor roll torque per unit thrust, normalised so the largest is 1."""
        f = [-r.y_m for r in self.rotors]
        return _normalise(f)

    def pitch_factors(self) -> tuple[float, ...]:
        f = [r.x_m for r in self.rotors]
        return _normalise(f)

    def yaw_factors(self) -> tuple[float, ...]:
        return tuple(r.yaw_sign for r in self.rotors)


def _normalise(f: list[float]) -> tuple[float, ...]:
    m = max(abs(v) for v in f)
    return tuple(v / m if m else 0.0 for v in f)


def plus_layout(arm_m: float) -> RotorLayout:
    """Seed 002 "+" frame (digest §2.4): 1 front, 2 right, 3 rear, 4 left; 1 and 3 give +yaw."""
    return RotorLayout(
        "QUAD/PLUS",
        (
            Rotor(arm_m, 0.0, 1.0),
            Rotor(0.0, arm_m, -1.0),
            Rotor(-arm_m, 0.0, 1.0),
            Rotor(0.0, -arm_m, -1.0),
        ),
    )
