"""Atmosphere (ISA troposphere) and steady wind with optional turbulence (RNG injected)."""

from __future__ import annotations

import math

import numpy as np

SEA_LEVEL_PRESSURE_PA = 101325.0
SEA_LEVEL_TEMP_K = 288.15
LAPSE_K_PER_M = 0.0065
GAS_CONSTANT_AIR = 287.05287
G0 = 9.80665
_EXPONENT = G0 / (GAS_CONSTANT_AIR * LAPSE_K_PER_M)


def isa_pressure_pa(alt_msl_m: float) -> float:
    """ISA static pressure at a geopotential altitude below 11 km."""
    return SEA_LEVEL_PRESSURE_PA * (1.0 - LAPSE_K_PER_M * alt_msl_m / SEA_LEVEL_TEMP_K) ** _EXPONENT


def isa_altitude_m(pressure_pa: float) -> float:
    """Inverse of `isa_pressure_pa`."""
    return SEA_LEVEL_TEMP_K / LAPSE_K_PER_M * (1.0 - (pressure_pa / SEA_LEVEL_PRESSURE_PA) ** (1.0 / _EXPONENT))


def isa_temperature_c(alt_msl_m: float) -> float:
    return SEA_LEVEL_TEMP_K - LAPSE_K_PER_M * alt_msl_m - 273.15


def one_minus_cos(x: float, dm: float) -> float:
    """The 1-cosine gust shape (seed 001 Eq.35, normalised, x in time): 0 before 0,
    (1 - cos(pi x / dm)) / 2 on (0, dm), 1 after."""
    if x <= 0.0:
        return 0.0
    if x >= dm:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * x / dm))


class Wind:
    """Steady wind from a direction plus first-order (Gauss-Markov) turbulence.

    speed_mps / from_deg follow ArduPilot's SIM_WIND_SPD / SIM_WIND_DIR (direction the wind
    blows *from*); turbulence_mps is the 1-sigma gust level with time constant tc_s.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        speed_mps: float = 0.0,
        from_deg: float = 180.0,
        turbulence_mps: float = 0.0,
        tc_s: float = 5.0,
    ) -> None:
        self.rng = rng
        self.speed_mps = speed_mps
        self.from_deg = from_deg
        self.turbulence_mps = turbulence_mps
        self.tc_s = tc_s
        self._gust = [0.0, 0.0, 0.0]

    def update(self, dt_s: float) -> tuple[float, float, float]:
        """Advance the turbulence by dt_s and return the wind velocity NED (m/s)."""
        to_rad = math.radians(self.from_deg + 180.0)
        n = self.speed_mps * math.cos(to_rad)
        e = self.speed_mps * math.sin(to_rad)
        if self.turbulence_mps > 0.0:
            a = math.exp(-dt_s / self.tc_s)
            s = self.turbulence_mps * math.sqrt(1.0 - a * a)
            r = self.rng.standard_normal(3)
            self._gust = [a * g + s * float(ri) for g, ri in zip(self._gust, r)]
        else:
            self._gust = [0.0, 0.0, 0.0]
        return n + self._gust[0], e + self._gust[1], 0.5 * self._gust[2]
