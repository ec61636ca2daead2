"""Sensor hardware models: truth in, quantised samples out, each with its own seeded RNG,
noise, bias, rate, delay and the resolution of a named real part.

| sensor | part modelled | full scale | bits | LSB |
|---|---|---|---|---|
| gyro | InvenSense ICM-20689 | +-2000 deg/s | 16 | 0.061 deg/s |
| accel | InvenSense ICM-20689 | +-16 g | 16 | 4.79e-3 m/s^2 |
| baro | Bosch BMP280 (pressure) | 300..1100 hPa | 20 | 0.0763 Pa |
| GPS | u-blox M8N (UBX-NAV-PVT) | lat/lon 1e-7 deg, height 1 mm, velocity 1 mm/s | | |
| mag | Honeywell HMC5883L, gain 1090 LSB/G | +-1.88 G (+-2048 counts) | 12 | 0.917 mG |
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np

from autopilot.frames import ned_to_geodetic, rotate_ned_to_frd
from autopilot.hal import BaroSample, GpsSample, ImuSample, MagSample
from plants.common.environment import isa_pressure_pa, isa_temperature_c
from plants.common.noise import NormalBlock

G0 = 9.80665


class Quantizer:
    """Uniform quantiser: `bits` over [lo, hi], rounding to the nearest level and clipping."""

    def __init__(self, lo: float, hi: float, bits: int) -> None:
        if not hi > lo or bits < 1:
            raise ValueError(f"quantiser needs hi > lo and bits >= 1, got [{lo}, {hi}] with {bits}")
        self.lo, self.hi, self.bits = lo, hi, bits
        self.lsb = (hi - lo) / (2**bits)
        self._max_level = 2**bits - 1
        self._inv_lsb = 1.0 / self.lsb

    def __call__(self, v: float) -> float:
        if v != v:  # NaN stays NaN so a fault is visible downstream
            return v
        level = round((v - self.lo) * self._inv_lsb)
        if level < 0:
            level = 0
        elif level > self._max_level:
            level = self._max_level
        return self.lo + level * self.lsb


class _DelayLine:
    """Holds samples until `delay_us` after they were taken."""

    def __init__(self, delay_us: int) -> None:
        self.delay_us = delay_us
        self._queue: deque = deque()

    def push_pop(self, now_us: int, sample):
        if self.delay_us == 0 and not self._queue:
            return sample  # what the queue would give back at once
        self._queue.append((now_us + self.delay_us, sample))
        out = None
        while self._queue and self._queue[0][0] <= now_us:
            out = self._queue.popleft()[1]
        return out


class Truth:
    """The slice of plant state a sensor may look at (mutable, refreshed by the vehicle)."""

    __slots__ = ("pos_ned_m", "vel_ned_mps", "q_ned_frd", "rates_frd_rads", "specific_force_frd")

    def __init__(self) -> None:
        self.pos_ned_m = (0.0, 0.0, 0.0)
        self.vel_ned_mps = (0.0, 0.0, 0.0)
        self.q_ned_frd = (1.0, 0.0, 0.0, 0.0)
        self.rates_frd_rads = (0.0, 0.0, 0.0)
        self.specific_force_frd = (0.0, 0.0, -G0)


class _SampledSensor:
    """What each sensor here keeps: its own RNG, its rate and the delay line of its samples."""

    def __init__(self, rng: np.random.Generator, rate_hz: int, delay_us: int) -> None:
        self.rng = rng
        self.rate_hz = rate_hz
        self._delay = _DelayLine(delay_us)


class Imu(_SampledSensor):
    """Gyro + accelerometer. Noise levels are attributes so SIM_ parameters can change them."""

    GYRO_Q = Quantizer(-math.radians(2000.0), math.radians(2000.0), 16)
    ACCEL_Q = Quantizer(-16 * G0, 16 * G0, 16)

    def __init__(
        self,
        rng: np.random.Generator,
        rate_hz: int = 400,
        delay_us: int = 0,
        gyro_noise_rads: float = math.radians(0.1),
        accel_noise_mps2: float = 0.05,
        gyro_bias_sigma_rads: float = math.radians(0.1),
        accel_bias_sigma_mps2: float = 0.03,
    ) -> None:
        super().__init__(rng, rate_hz, delay_us)
        self.gyro_noise_rads = gyro_noise_rads
        self.accel_noise_mps2 = accel_noise_mps2
        self.gyro_bias = tuple(float(b) for b in rng.normal(0.0, gyro_bias_sigma_rads, 3))
        self.accel_bias = tuple(float(b) for b in rng.normal(0.0, accel_bias_sigma_mps2, 3))
        # the six draws of a sample, 64 samples' worth at a time (the same numbers: noise.py)
        self.noise = NormalBlock(rng, size=6 * 64)

    def sample(self, now_us: int, truth: Truth) -> ImuSample | None:
        n0, n1, n2, n3, n4, n5 = self.noise.take(6)
        gs, as_ = self.gyro_noise_rads, self.accel_noise_mps2
        w, f, gb, ab = truth.rates_frd_rads, truth.specific_force_frd, self.gyro_bias, self.accel_bias
        s = ImuSample(
            now_us,
            _quantise3(self.GYRO_Q, w[0] + gb[0] + gs * n0, w[1] + gb[1] + gs * n1, w[2] + gb[2] + gs * n2),
            _quantise3(self.ACCEL_Q, f[0] + ab[0] + as_ * n3, f[1] + ab[1] + as_ * n4, f[2] + ab[2] + as_ * n5),
        )
        if self._delay.delay_us == 0:
            return s
        return self._delay.push_pop(now_us, s)


def _quantise3(q: Quantizer, a: float, b: float, c: float) -> tuple[float, float, float]:
    """(q(a), q(b), q(c)) with the quantiser's arithmetic written out (the IMU's hot path)."""
    lo, inv, lsb, top = q.lo, q._inv_lsb, q.lsb, q._max_level
    if a != a or b != b or c != c:  # NaN stays NaN so a fault is visible downstream
        return (q(a), q(b), q(c))
    la, lb, lc = round((a - lo) * inv), round((b - lo) * inv), round((c - lo) * inv)
    if not (0 <= la <= top and 0 <= lb <= top and 0 <= lc <= top):
        return (q(a), q(b), q(c))  # clipped: the quantiser's own path
    return (lo + la * lsb, lo + lb * lsb, lo + lc * lsb)


class Barometer(_SampledSensor):
    """Static pressure from the ISA at the true altitude; noise is given in metres (SIM_BARO_RND)."""

    PRESSURE_Q = Quantizer(30000.0, 110000.0, 20)
    TEMP_Q = Quantizer(-40.0, 85.0, 16)

    def __init__(
        self,
        rng: np.random.Generator,
        home_alt_msl_m: float,
        rate_hz: int = 50,
        delay_us: int = 20000,
        noise_m: float = 0.2,
        drift_mps: float = 0.0,
    ) -> None:
        super().__init__(rng, rate_hz, delay_us)
        self.home_alt_msl_m = home_alt_msl_m
        self.noise_m = noise_m
        self.drift_mps = drift_mps
        self.offset_m = float(rng.normal(0.0, 1.0))  # pressure offset, a few metres on real parts

    def sample(self, now_us: int, truth: Truth) -> BaroSample | None:
        alt = self.home_alt_msl_m - truth.pos_ned_m[2] + self.offset_m
        alt += self.drift_mps * now_us * 1e-6 + self.noise_m * float(self.rng.standard_normal())
        s = BaroSample(
            now_us, self.PRESSURE_Q(isa_pressure_pa(alt)), self.TEMP_Q(isa_temperature_c(self.home_alt_msl_m) + 10.0)
        )
        return self._delay.push_pop(now_us, s)


class Gps(_SampledSensor):
    """GNSS receiver: Gauss-Markov position error (noise_m 1-sigma, 5 s correlation), white
    velocity error, fixed lag, output quantised to UBX units. No fix for `lock_time_s`."""

    def __init__(
        self,
        rng: np.random.Generator,
        home: Sequence[float],
        rate_hz: int = 10,
        delay_us: int = 100000,
        noise_m: float = 0.3,
        vel_noise_mps: float = 0.05,
        num_sats: int = 12,
        lock_time_s: float = 2.0,
    ) -> None:
        super().__init__(rng, rate_hz, delay_us)
        self.home = (float(home[0]), float(home[1]), float(home[2]))
        self.noise_m = noise_m
        self.vel_noise_mps = vel_noise_mps
        self.num_sats = num_sats
        self.lock_time_s = lock_time_s
        self.enabled = True
        self._err = [0.0, 0.0, 0.0]
        self._corr = math.exp(-1.0 / (rate_hz * 5.0))

    def sample(self, now_us: int, truth: Truth) -> GpsSample | None:
        # the draws as floats: the same IEEE arithmetic as on numpy scalars, without their cost
        n0, n1, n2, n3, n4, n5 = self.rng.standard_normal(6).tolist()
        a = self._corr
        s = self.noise_m * math.sqrt(1.0 - a * a)
        e = self._err = [a * self._err[0] + s * n0, a * self._err[1] + s * n1, a * self._err[2] + 1.5 * s * n2]
        locked = self.enabled and now_us >= self.lock_time_s * 1e6
        if not locked:
            sample = GpsSample(now_us, 0, 0, 0, (0.0, 0.0, 0.0), 1, 0, 99.99, 99.99)
            return self._delay.push_pop(now_us, sample)
        pn, pe, pd = truth.pos_ned_m
        lat, lon, alt = ned_to_geodetic(self.home[0], self.home[1], self.home[2], pn + e[0], pe + e[1], pd + e[2])
        v, vs, err_m = truth.vel_ned_mps, self.vel_noise_mps, max(self.noise_m, 0.01)
        sample = GpsSample(
            now_us,
            lat_e7=int(round(lat * 1e7)),
            lon_e7=int(round(lon * 1e7)),
            alt_msl_mm=int(round(alt * 1000.0)),
            vel_ned_mps=(round(v[0] + vs * n3, 3), round(v[1] + vs * n4, 3), round(v[2] + vs * n5, 3)),
            fix_type=3,
            num_sats=self.num_sats,
            eph_m=err_m * 2.0,
            epv_m=err_m * 3.0,
        )
        return self._delay.push_pop(now_us, sample)


class Magnetometer(_SampledSensor):
    """Earth field rotated into the body, plus hard-iron offset and noise (SIM_MAG_RND, gauss)."""

    COUNTS_PER_GAUSS = 1090.0
    FIELD_Q = Quantizer(-2048 / 1090.0, 2048 / 1090.0, 12)

    def __init__(
        self,
        rng: np.random.Generator,
        field_ned_gauss: Sequence[float] = (0.22, 0.0, 0.42),
        rate_hz: int = 50,
        delay_us: int = 0,
        noise_gauss: float = 0.003,
        offset_sigma_gauss: float = 0.005,
    ) -> None:
        super().__init__(rng, rate_hz, delay_us)
        self.field_ned_gauss = tuple(field_ned_gauss)
        self.noise_gauss = noise_gauss
        self.offset = tuple(float(b) for b in rng.normal(0.0, offset_sigma_gauss, 3))

    def sample(self, now_us: int, truth: Truth) -> MagSample | None:
        b = rotate_ned_to_frd(truth.q_ned_frd, self.field_ned_gauss)
        n0, n1, n2 = self.rng.standard_normal(3).tolist()
        o, s = self.offset, self.noise_gauss
        smp = MagSample(
            now_us, _quantise3(self.FIELD_Q, b[0] + o[0] + s * n0, b[1] + o[1] + s * n1, b[2] + o[2] + s * n2)
        )
        return self._delay.push_pop(now_us, smp)
