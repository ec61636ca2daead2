"""Sensors of the 747 vehicle: truth in, quantised samples out, each with its own seeded RNG
(its unit normals read a block at a time: plants/common/noise.py, the same numbers).

The seed (Sec. 2-3, digest §3.5) names a Pitot tube for v and an L3G4200 gyro for r and models
no noise. We fly on these instead (a Pitot tube cannot see lateral velocity, digest §9.16):

| sensor | measures | part modelled / resolution | noise (1 sigma) | rate |
|---|---|---|---|---|
| rate gyro | p, r (FRD) | ICM-20689 at +-250 deg/s, 16 bit: 0.0076 deg/s | 0.02 deg/s, bias 0.01 deg/s | 50 Hz |
| AHRS | roll, heading | 16-bit angle words over +-180 deg: 0.0055 deg | 0.05 deg roll, 0.1 deg heading | 50 Hz |
| sideslip vane | beta (-> v = u0 tan beta) | 12-bit resolver over +-30 deg: 0.0146 deg | 0.05 deg | 50 Hz |
| GPS | position, ground velocity | u-blox M8N model of plants/common/sensors.py | 0.3 m (5 s Gauss-Markov) | 5 Hz, 100 ms lag |
"""

from __future__ import annotations

import math

import numpy as np

from autopilot.frames import wrap_pi
from autopilot.hal import AirDataSample, AttitudeSample, ImuSample
from plants.common.noise import NormalBlock
from plants.common.sensors import Quantizer

LEVEL_1G = (0.0, 0.0, -9.80665)  # what the accelerometer of RateGyro's ImuSample reads


class RateGyro:
    """Body rates p and r (q is not modelled: the plant has no pitch). Returned as an
    ImuSample whose accelerometer reads a level 1 g (the lateral model has no accel output)."""

    GYRO_Q = Quantizer(-math.radians(250.0), math.radians(250.0), 16)

    def __init__(
        self,
        rng: np.random.Generator,
        rate_hz: int = 50,
        noise_rads: float = math.radians(0.02),
        bias_sigma_rads: float = math.radians(0.01),
    ) -> None:
        self.rng = rng
        self.rate_hz = rate_hz
        self.noise_rads = noise_rads
        self.bias = tuple(float(b) for b in rng.normal(0.0, bias_sigma_rads, 2))
        self.noise = NormalBlock(rng)  # after the bias: the draws that followed it

    def sample(self, now_us: int, p_rads: float, r_rads: float) -> ImuSample:
        n0, n1 = self.noise.take(2)
        q = self.GYRO_Q
        s = self.noise_rads
        return ImuSample(now_us, (q(p_rads + self.bias[0] + s * n0), 0.0, q(r_rads + self.bias[1] + s * n1)), LEVEL_1G)


class Ahrs:
    """Roll and heading words of an attitude-heading reference."""

    ANGLE_Q = Quantizer(-math.pi, math.pi, 16)

    def __init__(
        self,
        rng: np.random.Generator,
        rate_hz: int = 50,
        roll_noise_rad: float = math.radians(0.05),
        heading_noise_rad: float = math.radians(0.1),
    ) -> None:
        self.rng = rng
        self.rate_hz = rate_hz
        self.roll_noise_rad = roll_noise_rad
        self.heading_noise_rad = heading_noise_rad
        self.noise = NormalBlock(rng)

    def sample(self, now_us: int, roll_rad: float, heading_rad: float) -> AttitudeSample:
        n0, n1 = self.noise.take(2)
        q = self.ANGLE_Q
        return AttitudeSample(
            now_us, q(roll_rad + self.roll_noise_rad * n0), q(wrap_pi(heading_rad + self.heading_noise_rad * n1))
        )


class SideslipVane:
    """Air-relative sideslip from a vane, with the true airspeed of the air-data computer
    (quantised to 0.01 m/s)."""

    BETA_Q = Quantizer(-math.radians(30.0), math.radians(30.0), 12)
    TAS_Q = Quantizer(0.0, 655.36, 16)

    def __init__(self, rng: np.random.Generator, rate_hz: int = 50, noise_rad: float = math.radians(0.05)) -> None:
        self.rng = rng
        self.rate_hz = rate_hz
        self.noise_rad = noise_rad
        self.noise = NormalBlock(rng)

    def sample(self, now_us: int, airspeed_mps: float, sideslip_rad: float) -> AirDataSample:
        n = self.noise.one()
        return AirDataSample(now_us, self.TAS_Q(airspeed_mps), self.BETA_Q(sideslip_rad + self.noise_rad * n))
