"""DORA's sensors as seed 001 §5 models them (digest §6), each with its own seeded RNG.

| sensor | seed part | error | quantiser | period |
|---|---|---|---|---|
| GPS | Garmin GPS 18 PC | Tab.1 budget, four Gauss-Markov terms per axis (below), 5.69 m per axis | 12 bits over +-1024 m per axis (LSB 0.5 m) | 1 s |
| compass | Honeywell "HMC6353" | N(0, 0.1^2) rad on psi | 8 bits over 360 deg (LSB 1.406 deg) | 0.01 s |
| altimeter | not in the seed (assumed) | N(0, 0.1^2) m | 16 bits over -100..1000 m | 0.1 s |

Choices the seed leaves open (digest §10 item 19), ours:
- GPS error: the seed's Eq.34 sums ephemeris, troposphere, ionosphere and multipath and drops
  the clock term (L268); Tab.1 gives their 1-sigma pseudorange errors 7.0, 3.6, 0.7 and 1.5 m
  (the printed 14.0 m total is the linear sum with the 1.2 m clock). Each becomes a first-order
  Gauss-Markov process per axis with sigma = term / sqrt(2) (HDOP 1, split equally over north
  and east; RSS 5.69 m per axis) and a correlation time typical of its physics (assumed):
  ephemeris 6 h (the broadcast orbit error grows between uploads), troposphere and ionosphere
  3 h, multipath 60 s (a static antenna: the reflections change with the satellites' motion,
  over minutes). The slow terms are
  nearly a bias over a 10 min flight, which is what Tab.2 shows: field and model means of the
  same size as their sigmas (digest §6.1). `tau_scale` scales every correlation time and
  `white=True` gives independent fixes of the same sigma (for comparison).
- GPS quantiser span: +-1024 m about home on each axis (12 bits, 0.5 m LSB); beyond it the
  fix clips, so missions stay within 1 km of home.
- Compass sigma 0.1 taken in radians (the seed gives no unit; MATLAB angles are radians);
  the quantiser spans one turn, so the reading wraps instead of clipping.
"""

from __future__ import annotations

import math

import numpy as np

from autopilot.frames import wrap_pi
from plants.common.noise import NormalBlock
from plants.common.sensors import Quantizer

# Tab.1 terms without the clock (Eq.34), metres 1-sigma, with our correlation times (s)
GPS_TERMS = (
    ("ephemeris", 7.0, 21600.0),
    ("troposphere", 3.6, 10800.0),
    ("ionosphere", 0.7, 10800.0),
    ("multipath", 1.5, 60.0),
)
GPS_SIGMA_M = math.sqrt(sum(t[1] ** 2 for t in GPS_TERMS)) / math.sqrt(2.0)  # 5.69 m per axis
GPS_SPAN_M = 1024.0
GPS_BITS = 12
GPS_PERIOD_S = 1.0
COMPASS_SIGMA_RAD = 0.1
COMPASS_BITS = 8
COMPASS_PERIOD_S = 0.01


class DoraGps:
    """Position fix (north, east) in metres from home: error, then 12-bit quantiser, then 1 Hz.
    The error terms start from their stationary distribution, so a run starts with a bias."""

    def __init__(
        self,
        rng: np.random.Generator,
        scale: float = 1.0,
        tau_scale: float = 1.0,
        white: bool = False,
        span_m: float = GPS_SPAN_M,
        bits: int = GPS_BITS,
        period_s: float = GPS_PERIOD_S,
    ) -> None:
        self.rng = rng
        self.period_s = period_s
        self.quant = Quantizer(-span_m, span_m, bits)
        self.scale = scale
        self.white = white
        self._sig = [t[1] / math.sqrt(2.0) for t in GPS_TERMS]
        self._a = [math.exp(-period_s / (t[2] * tau_scale)) for t in GPS_TERMS]
        self._err = [
            [s * float(z) for s, z in zip(self._sig, rng.standard_normal(len(GPS_TERMS)))] for _axis in range(2)
        ]
        self.enabled = True

    @property
    def sigma_m(self) -> float:
        """Total 1-sigma error per axis."""
        return self.scale * math.sqrt(sum(s * s for s in self._sig))

    def error(self) -> tuple[float, float]:
        return (self.scale * sum(self._err[0]), self.scale * sum(self._err[1]))

    def sample(self, pn_m: float, pe_m: float) -> tuple[float, float]:
        """One fix from the true position; call once per period."""
        n = self.rng.standard_normal((2, len(GPS_TERMS)))
        if self.white:
            tot = self.sigma_m / self.scale if self.scale else 0.0
            self._err = [[tot * float(n[0, 0])], [tot * float(n[1, 0])]]
        else:
            for ax in range(2):
                e = self._err[ax]
                for i, (a, s) in enumerate(zip(self._a, self._sig)):
                    e[i] = a * e[i] + s * math.sqrt(1.0 - a * a) * float(n[ax, i])
        ex, ey = self.error()
        return self.quant(pn_m + ex), self.quant(pe_m + ey)


class DoraCompass:
    """Heading: psi + N(0, sigma^2), wrapped, quantised to 8 bits over one turn, 100 Hz."""

    def __init__(
        self,
        rng: np.random.Generator,
        sigma_rad: float = COMPASS_SIGMA_RAD,
        bits: int = COMPASS_BITS,
        period_s: float = COMPASS_PERIOD_S,
    ) -> None:
        self.rng = rng
        self.sigma_rad = sigma_rad
        self.period_s = period_s
        self.quant = Quantizer(-math.pi, math.pi, bits)
        self.noise = NormalBlock(rng)  # the generator's unit normals, a block at a time
        self._top = math.pi - 0.5 * self.quant.lsb  # from here up v would round to +pi

    def sample(self, psi_rad: float) -> float:
        v = wrap_pi(psi_rad + self.sigma_rad * self.noise.one())
        if v >= self._top:  # would round to +pi: that level is -pi
            v -= 2.0 * math.pi
        return self.quant(v)


class DoraAltimeter:
    """Height above home for the altitude loop (the seed models none; assumed barometer-like)."""

    def __init__(self, rng: np.random.Generator, sigma_m: float = 0.1, period_s: float = 0.1) -> None:
        self.rng = rng
        self.sigma_m = sigma_m
        self.period_s = period_s
        self.quant = Quantizer(-100.0, 1000.0, 16)
        self.noise = NormalBlock(rng)

    def sample(self, h_m: float) -> float:
        return self.quant(h_m + self.sigma_m * self.noise.one())
