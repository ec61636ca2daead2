"""State estimation from sensor samples only: a GPS-aided complementary attitude filter
(Mahony-style, with gyro-bias integral) and a filterpy Kalman filter for NED position and
velocity driven by the rotated accelerometer, with delayed GPS and baro measurements
compensated from a short state history."""

from __future__ import annotations

import math
import sys
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from autopilot.frames import euler_to_quat, geodetic_to_ne, quat_to_euler, rotate_frd_to_ned, rotate_ned_to_frd, wrap_pi
from autopilot.hal import BaroSample, GpsSample, ImuSample, MagSample

if TYPE_CHECKING:
    from filterpy.kalman import KalmanFilter

GRAVITY_MPS2 = 9.80665
_SEA_LEVEL_PA = 101325.0
NAV_DIVIDER = 4
GPS_TIMEOUT_US = 1_000_000


def _baro_alt_m(pressure_pa: float) -> float:
    return 44330.77 * (1.0 - (pressure_pa / _SEA_LEVEL_PA) ** 0.190263)


def _inv(s: np.ndarray) -> np.ndarray:
    """filterpy's innovation-covariance inverse: 1 / s for the baro's 1 x 1 (what LAPACK's
    inverse gives for it, bit for bit, without its call overhead), numpy.linalg.inv otherwise."""
    if s.shape == (1, 1):
        return np.array([[1.0 / s[0, 0]]])
    return np.linalg.inv(s)


def attitude_step(q, b, w, f, acc_ref, mag_err, kp, kidt, dt):
    """One IMU period of the complementary attitude filter: the gyro w less the bias b,
    corrected by the tilt error (specific force f against the GPS-derived acceleration
    acc_ref) and the held heading error mag_err, with gains kp and ki * dt = kidt. Returns
    (q, bias, rates, accel_ned). Float arithmetic on tuples only, so numba compiles this
    source to the same bits (autopilot/navfilter_kernel.py)."""
    gx, gy, gz = w[0] - b[0], w[1] - b[1], w[2] - b[2]
    qw, qx, qy, qz = q
    # body->NED rotation matrix, used for every rotation below
    r00 = 1 - 2 * (qy * qy + qz * qz)
    r01 = 2 * (qx * qy - qw * qz)
    r02 = 2 * (qx * qz + qw * qy)
    r10 = 2 * (qx * qy + qw * qz)
    r11 = 1 - 2 * (qx * qx + qz * qz)
    r12 = 2 * (qy * qz - qw * qx)
    r20 = 2 * (qx * qz - qw * qy)
    r21 = 2 * (qy * qz + qw * qx)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    # tilt error: measured specific-force direction vs. the one predicted from the
    # GPS-derived acceleration, both in the body frame
    fx, fy, fz = f
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    ex, ey, ez = mag_err
    if 0.5 * GRAVITY_MPS2 < fn < 1.5 * GRAVITY_MPS2:
        an, ae, ad = acc_ref[0], acc_ref[1], acc_ref[2] - GRAVITY_MPS2
        px, py, pz = (
            r00 * an + r10 * ae + r20 * ad,
            r01 * an + r11 * ae + r21 * ad,
            r02 * an + r12 * ae + r22 * ad,
        )
        k = 1.0 / (fn * math.sqrt(px * px + py * py + pz * pz))
        ex += (fy * pz - fz * py) * k
        ey += (fz * px - fx * pz) * k
        ez += (fx * py - fy * px) * k
    bias = (b[0] - kidt * ex, b[1] - kidt * ey, b[2] - kidt * ez)
    wx, wy, wz = gx + kp * ex, gy + kp * ey, gz + kp * ez
    h = 0.5 * dt
    qw, qx, qy, qz = (
        qw + h * (-qx * wx - qy * wy - qz * wz),
        qx + h * (qw * wx + qy * wz - qz * wy),
        qy + h * (qw * wy - qx * wz + qz * wx),
        qz + h * (qw * wz + qx * wy - qy * wx),
    )
    n = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    accel_ned = (
        r00 * fx + r01 * fy + r02 * fz,
        r10 * fx + r11 * fy + r12 * fz,
        r20 * fx + r21 * fy + r22 * fz + GRAVITY_MPS2,
    )
    return (qw * n, qx * n, qy * n, qz * n), bias, (gx, gy, gz), accel_ned


@dataclass(slots=True)
class Estimate:
    """What the controllers fly on. Position is NED from the estimator origin. Treat it as
    immutable (nothing writes to one); it is not frozen because one is built at every control
    tick and read dozens of times, and a slots dataclass is the fastest at both."""

    time_us: int
    q_ned_frd: tuple[float, float, float, float]
    euler_rad: tuple[float, float, float]
    rates_frd_rads: tuple[float, float, float]
    pos_ned_m: tuple[float, float, float]
    vel_ned_mps: tuple[float, float, float]
    accel_ned_mps2: tuple[float, float, float]
    origin: tuple[float, float, float] | None  # lat deg, lon deg, alt MSL m
    attitude_ok: bool
    position_ok: bool


@dataclass
class EstimatorConfig:
    att_kp: float = 0.3  # accel/mag correction gain (rad/s per rad)
    att_ki: float = 0.02  # gyro bias integral gain
    accel_noise_mps2: float = 0.6  # KF process noise on the acceleration input
    gps_pos_noise_m: float = 0.5
    gps_vel_noise_mps: float = 0.15
    baro_noise_m: float = 0.4
    mag_declination_rad: float = 0.0


class Estimator:
    """Fed by `imu`, `gps`, `baro`, `mag` calls in time order; `estimate()` gives the result."""

    HISTORY_S = 0.5
    _attitude_step = staticmethod(attitude_step)  # an instance's is the compiled one once swapped

    def __init__(self, config: EstimatorConfig | None = None, imu_rate_hz: int = 400) -> None:
        self.cfg = config or EstimatorConfig()
        self.dt = 1.0 / imu_rate_hz
        self.q = (1.0, 0.0, 0.0, 0.0)
        self.gyro_bias = (0.0, 0.0, 0.0)
        self.rates = (0.0, 0.0, 0.0)
        self.accel_ned = (0.0, 0.0, 0.0)
        self._att_init = False
        self._att_samples = 0
        self._acc_ref = (0.0, 0.0, 0.0)  # tuples, as the compiled attitude step takes them
        self._last_gps_vel: tuple[float, float, float] | None = None
        self._last_gps_us = 0
        self._mag: tuple[float, float, float] | None = None
        self._mag_err = (0.0, 0.0, 0.0)
        self.origin: tuple[float, float, float] | None = None
        self._baro_ground: list[float] = []
        self._baro_ref_m: float | None = None
        self.time_us = 0
        self._acc_sum = [0.0, 0.0, 0.0]
        self._acc_n = 0
        self._kf: KalmanFilter | None = None  # built when the origin is set (see kf)
        self._fast_filter = None  # navfilter_kernel.fast_methods once use_compiled_filter agreed
        self._x0 = np.zeros(6)  # the navigation state until then
        self._h_gps = np.zeros((5, 6))
        self._h_gps[0, 0] = self._h_gps[1, 1] = 1.0
        self._h_gps[2, 3] = self._h_gps[3, 4] = self._h_gps[4, 5] = 1.0
        self._r_gps = np.diag([self.cfg.gps_pos_noise_m**2] * 2 + [self.cfg.gps_vel_noise_mps**2] * 3)
        self._h_baro = np.zeros((1, 6))
        self._h_baro[0, 2] = 1.0
        self._r_baro = np.array([[self.cfg.baro_noise_m**2]])
        self._history: deque = deque(maxlen=int(self.HISTORY_S * imu_rate_hz / NAV_DIVIDER) + 2)
        self.gps_updates = 0
        self._last_gps_fuse_us = 0
        self.baro_updates = 0

    @property
    def kf(self) -> KalmanFilter:
        """The filterpy navigation filter, built at its first use, when the origin is set:
        filterpy takes seconds to import, and nothing before the first fix needs it."""
        if self._kf is None:
            self._kf = self._make_kf()
        return self._kf

    def _make_kf(self) -> KalmanFilter:
        from filterpy.kalman import KalmanFilter

        kf = KalmanFilter(dim_x=6, dim_z=5, dim_u=3)
        dt = self.dt * NAV_DIVIDER
        kf.F = np.eye(6)
        kf.F[0:3, 3:6] = np.eye(3) * dt
        kf.B = np.vstack([np.eye(3) * 0.5 * dt * dt, np.eye(3) * dt])
        qa = self.cfg.accel_noise_mps2**2
        g = kf.B
        kf.Q = g @ g.T * qa
        kf.x = self._x0
        kf.P = np.diag([100.0, 100.0, 100.0, 10.0, 10.0, 10.0])
        kf.inv = _inv
        if self._fast_filter is not None:
            for name, fn in self._fast_filter(kf).items():
                setattr(kf, name, fn)
        return kf

    def use_compiled_filter(self, kernel) -> bool:
        """Step the attitude filter and the navigation filter with the compiled attitude step,
        predict and update of `kernel` (autopilot/navfilter_kernel.py, loaded by the caller),
        if on random cases they give the Python results (filterpy's state and covariance) bit
        for bit; else a warning and the Python steps stay. Safe while the vehicle runs in
        another thread: both give the same bits."""
        if self._fast_filter is not None:
            return True
        gps, baro = (self._r_gps, self._h_gps), (self._r_baro, self._h_baro)
        if not (kernel.attitude_agrees() and kernel.agrees(self._make_kf(), self._make_kf(), gps, baro)):
            print("warning: the compiled estimator steps differ from the Python ones; not used", file=sys.stderr)
            return False
        self._attitude_step = kernel.attitude_step
        self._fast_filter = kernel.fast_methods
        if self._kf is not None:
            for name, fn in kernel.fast_methods(self._kf).items():
                setattr(self._kf, name, fn)
        return True

    # -- samples ----------------------------------------------------------------------------
    def imu(self, s: ImuSample) -> None:
        """Propagate attitude and the navigation filter by one IMU period."""
        self.time_us = s.time_us
        f = s.accel_frd_mps2
        if not self._att_init:
            self._init_attitude(f)
            return
        cfg, dt = self.cfg, self.dt
        self.q, self.gyro_bias, self.rates, self.accel_ned = self._attitude_step(
            self.q, self.gyro_bias, s.gyro_frd_rads, f, self._acc_ref, self._mag_err, cfg.att_kp, cfg.att_ki * dt, dt
        )
        if self.origin is not None:
            # the navigation filter runs at imu_rate / NAV_DIVIDER on the mean acceleration,
            # as ArduPilot's EKF down-samples its IMU
            acc = self._acc_sum
            acc[0] += self.accel_ned[0]
            acc[1] += self.accel_ned[1]
            acc[2] += self.accel_ned[2]
            self._acc_n += 1
            if self._acc_n == NAV_DIVIDER:
                self.kf.predict(u=np.array(acc) / NAV_DIVIDER)
                self._history.append((s.time_us, self.kf.x.copy()))
                self._acc_sum = [0.0, 0.0, 0.0]
                self._acc_n = 0

    def _init_attitude(self, f) -> None:
        self._att_samples += 1
        if self._att_samples < 10 or self._mag is None:
            return
        roll = math.atan2(-f[1], -f[2])
        pitch = math.atan2(f[0], math.sqrt(f[1] ** 2 + f[2] ** 2))
        q0 = euler_to_quat(roll, pitch, 0.0)
        m = rotate_frd_to_ned(q0, self._mag)
        yaw = wrap_pi(self.cfg.mag_declination_rad - math.atan2(m[1], m[0]))
        self.q = euler_to_quat(roll, pitch, yaw)
        self._att_init = True

    def mag(self, s: MagSample) -> None:
        """Heading correction from the field direction (held until the next sample)."""
        self._mag = s.field_frd_gauss
        if self._att_init:
            m_ned = rotate_frd_to_ned(self.q, self._mag)
            heading_err = wrap_pi(math.atan2(m_ned[1], m_ned[0]) - self.cfg.mag_declination_rad)
            self._mag_err = rotate_ned_to_frd(self.q, (0.0, 0.0, -heading_err))

    def gps(self, s: GpsSample) -> None:
        """Set the origin at the first 3D fix, then fuse NE position and NED velocity."""
        if s.fix_type < 3:
            return
        lat, lon, alt = s.lat_e7 * 1e-7, s.lon_e7 * 1e-7, s.alt_msl_mm * 1e-3
        v = s.vel_ned_mps
        if self._last_gps_vel is not None and s.time_us > self._last_gps_us:
            dt = (s.time_us - self._last_gps_us) * 1e-6
            k = min(1.0, dt / 0.3)
            a, v0 = self._acc_ref, self._last_gps_vel
            self._acc_ref = tuple(a[i] + k * ((v[i] - v0[i]) / dt - a[i]) for i in range(3))
        self._last_gps_vel, self._last_gps_us = v, s.time_us
        if self.origin is None:
            if not self._att_init or self._baro_ref_m is None:
                return
            self.origin = (lat, lon, alt)
            self.kf.x = np.array([0.0, 0.0, self.kf.x[2], v[0], v[1], v[2]])
            return
        n, e = geodetic_to_ne(self.origin[0], self.origin[1], lat, lon)
        z = np.array([n, e, v[0], v[1], v[2]])
        z += self._h_gps @ self._shift_since(s.time_us)
        self.kf.update(z, R=self._r_gps, H=self._h_gps)
        self.gps_updates += 1
        self._last_gps_fuse_us = s.time_us

    def baro(self, s: BaroSample) -> None:
        alt = _baro_alt_m(s.pressure_pa)
        if self._baro_ref_m is None:
            self._baro_ground.append(alt)
            if len(self._baro_ground) >= 25:
                self._baro_ref_m = sum(self._baro_ground) / len(self._baro_ground)
                (self._kf.x if self._kf is not None else self._x0)[2] = 0.0
            return
        if self.origin is None:
            return
        z = np.array([-(alt - self._baro_ref_m)])
        z += self._h_baro @ self._shift_since(s.time_us)
        self.kf.update(z, R=self._r_baro, H=self._h_baro)
        self.baro_updates += 1

    def _shift_since(self, t_us: int) -> np.ndarray:
        """How far the state moved since t_us (to bring a delayed measurement forward)."""
        if not self._history or t_us >= self._history[-1][0]:
            return np.zeros(6)
        now = self._history[-1][1]
        for ht, hx in reversed(self._history):
            if ht <= t_us:
                return now - hx
        return now - self._history[0][1]

    # -- output -----------------------------------------------------------------------------
    @property
    def position_ok(self) -> bool:
        """A horizontal position worth flying on: GPS fused in the last GPS_TIMEOUT_US."""
        return (
            self.origin is not None
            and self.gps_updates >= 5
            and self.baro_updates >= 5
            and self.time_us - self._last_gps_fuse_us < GPS_TIMEOUT_US
        )

    def estimate(self) -> Estimate:
        pn, pe, pd, vn, ve, vd = (self._kf.x if self._kf is not None else self._x0).tolist()
        return Estimate(
            self.time_us,
            self.q,
            quat_to_euler(self.q),
            self.rates,
            (pn, pe, pd),
            (vn, ve, vd),
            self.accel_ned,
            self.origin,
            self._att_init,
            self.position_ok,
        )
