"""Estimator on synthetic, noise-free sensor samples (simulated time, 400 Hz IMU): attitude
from accelerometer and magnetometer, gyro-bias learning, position_ok gating and delayed-GPS
compensation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.estimation import Estimator
from autopilot.frames import euler_to_quat, geodetic_to_ne, ned_to_geodetic, quat_to_euler, rotate_ned_to_frd, wrap_pi
from autopilot.hal import BaroSample, GpsSample, ImuSample, MagSample
from plants.common.environment import isa_pressure_pa

G = 9.80665
FIELD_NED = (0.22, 0.0, 0.42)
HOME = (47.3977, 8.5456, 488.0)
IMU_US = 2500  # 400 Hz


def _mag_for(roll, pitch, yaw):
    return rotate_ned_to_frd(euler_to_quat(roll, pitch, yaw), FIELD_NED)


class Feed:
    """Drives an Estimator with samples of a level vehicle moving at constant velocity."""

    def __init__(
        self,
        yaw=0.0,
        gyro=(0.0, 0.0, 0.0),
        vel=(0.0, 0.0, 0.0),
        gps_delay_us=0,
        gps_fix=3,
        baro=True,
        mag=True,
        baro_delay_us=0,
        climb_after_us=0,
    ):
        self.e = Estimator()
        self.k = 0
        self.mag = _mag_for(0.0, 0.0, yaw)
        self.gyro, self.vel, self.gps_delay_us = gyro, vel, gps_delay_us
        self.baro_delay_us, self.climb_after_us = baro_delay_us, climb_after_us
        self.gps_fix, self.use_baro, self.use_mag = gps_fix, baro, mag

    def truth_ned(self, t_us):
        return tuple(v * t_us * 1e-6 for v in self.vel[:2]) + (self.down_m(t_us),)

    def down_m(self, t_us):
        """Vertical motion (vel[2]) starts at climb_after_us, so the baro reference is taken still."""
        return self.vel[2] * max(0, t_us - self.climb_after_us) * 1e-6

    def vel_at(self, t_us):
        return (self.vel[0], self.vel[1], self.vel[2] if t_us >= self.climb_after_us else 0.0)

    def run(self, seconds):
        e = self.e
        for _ in range(round(seconds * 400)):
            k, t = self.k, self.k * IMU_US
            if self.use_mag and k % 8 == 0:  # 50 Hz
                e.mag(MagSample(t, self.mag))
            if self.use_baro and k % 8 == 4 and t >= self.baro_delay_us:  # 50 Hz
                taken = t - self.baro_delay_us
                e.baro(BaroSample(taken, isa_pressure_pa(HOME[2] - self.down_m(taken)), 25.0))
            if self.gps_fix is not None and k % 40 == 0 and t >= self.gps_delay_us:  # 10 Hz
                taken = t - self.gps_delay_us
                lat, lon, alt = ned_to_geodetic(*HOME, *self.truth_ned(taken))
                locked = self.gps_fix >= 3
                e.gps(
                    GpsSample(
                        taken,
                        round(lat * 1e7) if locked else 0,
                        round(lon * 1e7) if locked else 0,
                        round(alt * 1000) if locked else 0,
                        self.vel_at(taken),
                        self.gps_fix,
                        12 if locked else 0,
                        0.6,
                        0.9,
                    )
                )
            e.imu(ImuSample(t, self.gyro, (0.0, 0.0, -G)))
            self.k += 1
        return e


def test_attitude_initialises_level_with_the_magnetometer_heading():
    yaw = math.radians(123.0)
    e = Feed(yaw=yaw, gps_fix=None).run(0.5)
    est = e.estimate()
    assert est.attitude_ok
    roll, pitch, y = est.euler_rad
    assert abs(roll) < 1e-9 and abs(pitch) < 1e-9
    assert wrap_pi(y - yaw) == pytest.approx(0.0, abs=1e-6)


def test_attitude_is_not_initialised_without_a_magnetometer():
    e = Feed(mag=False, gps_fix=None).run(1.0)
    assert not e.estimate().attitude_ok


def test_attitude_error_converges_back_to_level_and_the_known_yaw():
    yaw = math.radians(-60.0)
    f = Feed(yaw=yaw, gps_fix=None)
    f.run(0.5)
    f.e.q = euler_to_quat(math.radians(10.0), math.radians(-8.0), yaw + math.radians(30.0))
    f.run(60.0)
    roll, pitch, y = quat_to_euler(f.e.q)
    assert abs(math.degrees(roll)) < 0.2
    assert abs(math.degrees(pitch)) < 0.2
    assert abs(math.degrees(wrap_pi(y - yaw))) < 0.2


def test_constant_gyro_offset_is_learnt_as_gyro_bias_within_20_percent_in_60_s():
    offset = 0.01
    yaw = math.radians(40.0)
    e = Feed(yaw=yaw, gyro=(offset, -offset, offset), gps_fix=None).run(60.0)
    assert e.gyro_bias == pytest.approx([offset, -offset, offset], rel=0.2)
    # and the attitude did not drift away with the offset (60 s x 0.01 rad/s would be 34 deg)
    roll, pitch, y = e.estimate().euler_rad
    assert abs(roll) < math.radians(0.5) and abs(pitch) < math.radians(0.5)
    assert abs(wrap_pi(y - yaw)) < math.radians(0.5)


def test_position_not_ok_without_a_3d_fix():
    e = Feed(gps_fix=1).run(3.0)
    assert e.origin is None and not e.position_ok


def test_position_not_ok_with_a_fix_but_no_baro():
    e = Feed(baro=False).run(3.0)
    assert e.origin is None and not e.position_ok


def test_position_ok_only_after_3d_fix_and_baro_samples():
    f = Feed(gps_fix=1)
    f.run(2.0)  # baro reference taken, GPS without fix
    assert not f.e.position_ok
    f.gps_fix = 3
    f.run(0.2)  # origin at the first fix, not enough updates yet
    assert f.e.origin is not None
    assert not f.e.position_ok
    f.run(1.0)
    assert f.e.gps_updates >= 5 and f.e.baro_updates >= 5
    assert f.e.position_ok and f.e.estimate().position_ok
    assert f.e.origin[0] == pytest.approx(HOME[0], abs=1e-7)
    assert f.e.origin[1] == pytest.approx(HOME[1], abs=1e-7)


def _position_error(feed: Feed) -> float:
    e = feed.e
    on, oe = geodetic_to_ne(HOME[0], HOME[1], e.origin[0], e.origin[1])
    tn, te, _ = feed.truth_ned(e.time_us)
    pn, pe, _ = e.estimate().pos_ned_m
    return math.hypot(pn - (tn - on), pe - (te - oe))


def test_delayed_baro_does_not_make_the_altitude_lag_by_climb_rate_times_delay():
    """A steady 2 m/s climb with the baro 0.2 s late: the baro is the only height measurement
    (GPS gives the vertical velocity), so without bringing the late sample forward the height
    would lag the climb by 0.4 m. The estimate must match the same climb with a prompt baro."""
    vel = (0.0, 0.0, -2.0)
    delay_s = 0.2
    kw = dict(vel=vel, climb_after_us=3_000_000)
    late = Feed(baro_delay_us=round(delay_s * 1e6), **kw)
    prompt = Feed(**kw)
    late.run(15.0)
    prompt.run(15.0)
    lag_if_uncompensated = abs(vel[2]) * delay_s  # 0.4 m
    z_late, z_prompt = late.e.estimate().pos_ned_m[2], prompt.e.estimate().pos_ned_m[2]
    assert z_prompt == pytest.approx(-2.0 * 12.0, abs=0.3)  # it did climb 24 m
    assert abs(z_late - z_prompt) < 0.2 * lag_if_uncompensated
    assert late.e.estimate().vel_ned_mps[2] == pytest.approx(vel[2], abs=0.02)


def test_delayed_gps_does_not_make_the_estimate_lag_by_velocity_times_delay():
    vel = (5.0, 3.0, 0.0)
    delay_s = 0.1
    f = Feed(vel=vel, gps_delay_us=round(delay_s * 1e6))
    f.run(20.0)
    lag_if_uncompensated = math.hypot(*vel) * delay_s  # 0.58 m
    err = _position_error(f)
    assert err < 0.2 * lag_if_uncompensated
    np.testing.assert_allclose(f.e.estimate().vel_ned_mps, vel, atol=0.01)
