"""Sensor hardware models: quantiser, part resolutions, seeded determinism, GPS units,
delay line and lock time, barometer against the ISA, magnetometer resolution."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.frames import euler_to_quat, ned_to_geodetic
from plants.common.environment import isa_altitude_m, isa_pressure_pa
from plants.common.sensors import G0, Barometer, Gps, Imu, Magnetometer, Quantizer, Truth

HOME = (47.3977, 8.5456, 488.0)


def _truth(
    pos=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), q=(1.0, 0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0), f=(0.0, 0.0, -G0)
) -> Truth:
    t = Truth()
    t.pos_ned_m, t.vel_ned_mps, t.q_ned_frd, t.rates_frd_rads, t.specific_force_frd = pos, vel, q, rates, f
    return t


# -- Quantizer -----------------------------------------------------------------------------
def test_quantizer_lsb_is_span_over_two_to_the_bits():
    assert Quantizer(-1.0, 1.0, 3).lsb == 0.25
    assert Quantizer(0.0, 10.0, 10).lsb == pytest.approx(10.0 / 1024, rel=1e-15)


def test_quantizer_rounds_to_nearest_level():
    q = Quantizer(-1.0, 1.0, 3)  # levels -1, -0.75, ..., 0.75
    assert q(0.1) == 0.0  # 4.4 levels up -> 4
    assert q(0.13) == 0.25  # 4.52 -> 5
    assert q(-0.6) == -0.5  # 1.6 -> 2
    assert q(-0.63) == -0.75  # 1.48 -> 1
    assert q(0.5) == 0.5  # exact level unchanged


def test_quantizer_clips_at_both_ends():
    q = Quantizer(-1.0, 1.0, 3)
    assert q(-7.0) == -1.0
    assert q(0.9) == 0.75  # top level is hi - lsb (as a signed ADC: +32767)
    assert q(1e9) == 0.75


def test_quantizer_passes_nan_through():
    assert math.isnan(Quantizer(-1.0, 1.0, 8)(math.nan))


def test_quantizer_refuses_empty_range_or_zero_bits():
    with pytest.raises(ValueError):
        Quantizer(1.0, 1.0, 8)
    with pytest.raises(ValueError):
        Quantizer(0.0, 1.0, 0)


def test_quantizer_error_is_at_most_half_an_lsb_inside_the_range():
    q = Quantizer(-3.0, 5.0, 12)
    for v in np.linspace(-2.9, 4.9, 997):
        assert abs(q(float(v)) - v) <= 0.5 * q.lsb + 1e-12


# -- part resolutions ----------------------------------------------------------------------
def test_imu_gyro_lsb_is_4000_deg_per_s_over_65536_in_rad_per_s():
    assert Imu.GYRO_Q.lsb == pytest.approx(math.radians(4000.0) / 65536, rel=1e-12)
    assert Imu.GYRO_Q.lsb == pytest.approx(1.0653e-3, rel=1e-4)


def test_imu_accel_lsb_is_32_g_over_65536():
    assert Imu.ACCEL_Q.lsb == pytest.approx(32 * 9.80665 / 65536, rel=1e-12)
    assert Imu.ACCEL_Q.lsb == pytest.approx(4.7884e-3, rel=1e-4)


def test_magnetometer_lsb_is_one_count_of_1090_per_gauss():
    assert Magnetometer.FIELD_Q.lsb == pytest.approx(1 / 1090.0, rel=1e-12)


def test_magnetometer_samples_are_whole_counts_at_1090_per_gauss():
    mag = Magnetometer(np.random.default_rng(3))
    truth = _truth(q=euler_to_quat(0.1, -0.2, 1.0))
    for k in range(50):
        s = mag.sample(k * 20000, truth)
        for b in s.field_frd_gauss:
            counts = b * 1090.0
            assert abs(counts - round(counts)) < 1e-9


def test_imu_samples_are_whole_lsb_multiples():
    imu = Imu(np.random.default_rng(1))
    truth = _truth(rates=(0.3, -0.1, 0.05), f=(0.5, -0.2, -9.7))
    gq, aq = Imu.GYRO_Q, Imu.ACCEL_Q
    for k in range(20):
        s = imu.sample(k * 2500, truth)
        for w in s.gyro_frd_rads:
            lv = (w - gq.lo) / gq.lsb
            assert abs(lv - round(lv)) < 1e-6
        for a in s.accel_frd_mps2:
            lv = (a - aq.lo) / aq.lsb
            assert abs(lv - round(lv)) < 1e-6


# -- determinism ---------------------------------------------------------------------------
def _series(make, seed, n=40, period_us=10000):
    sensor = make(np.random.default_rng(seed))
    truth = _truth(
        pos=(1.0, 2.0, -3.0),
        vel=(0.5, 0.0, 0.0),
        q=euler_to_quat(0.05, 0.02, 0.3),
        rates=(0.01, 0.02, 0.03),
        f=(0.1, 0.0, -9.8),
    )
    out = []
    for k in range(n):
        s = sensor.sample(3_000_000 + k * period_us, truth)
        if s is not None:
            out.append(s)
    assert len(out) > 10
    return out


SENSORS = {
    "imu": lambda rng: Imu(rng),
    "baro": lambda rng: Barometer(rng, HOME[2]),
    "gps": lambda rng: Gps(rng, HOME, lock_time_s=0.0, delay_us=0),
    "mag": lambda rng: Magnetometer(rng),
}


@pytest.mark.parametrize("kind", sorted(SENSORS))
def test_same_seed_gives_identical_samples(kind):
    assert _series(SENSORS[kind], 42) == _series(SENSORS[kind], 42)


@pytest.mark.parametrize("kind", sorted(SENSORS))
def test_different_seeds_give_different_samples(kind):
    a, b = _series(SENSORS[kind], 42), _series(SENSORS[kind], 43)
    assert len(a) == len(b)
    differing = sum(x != y for x, y in zip(a, b))
    assert differing >= len(a) // 2


# -- GPS -----------------------------------------------------------------------------------
def test_gps_reports_lat_lon_as_integers_in_1e7_degrees():
    gps = Gps(np.random.default_rng(5), HOME, noise_m=0.0, vel_noise_mps=0.0, delay_us=0, lock_time_s=0.0)
    pos = (120.0, -45.0, -30.0)
    s = gps.sample(1_000_000, _truth(pos=pos, vel=(1.2346, -0.5004, 0.25)))
    lat, lon, alt = ned_to_geodetic(*HOME, *pos)
    assert isinstance(s.lat_e7, int) and isinstance(s.lon_e7, int) and isinstance(s.alt_msl_mm, int)
    assert s.lat_e7 == round(lat * 1e7) and s.lon_e7 == round(lon * 1e7)
    assert s.alt_msl_mm == round((HOME[2] + 30.0) * 1000)
    assert s.vel_ned_mps == (1.235, -0.5, 0.25)  # 1 mm/s resolution
    assert s.fix_type == 3 and s.num_sats == 12


def test_gps_delay_line_returns_the_sample_taken_delay_earlier():
    delay_us = 100_000
    gps = Gps(np.random.default_rng(5), HOME, noise_m=0.0, vel_noise_mps=0.0, delay_us=delay_us, lock_time_s=0.0)
    period = 100_000
    out = []
    for k in range(12):
        t = k * period
        # the vehicle moves 1 m north per sample, so each position identifies its time
        s = gps.sample(t, _truth(pos=(float(k), 0.0, 0.0)))
        out.append((t, s))
    assert out[0][1] is None  # nothing is due at t = 0
    for t, s in out[1:]:
        assert s.time_us == t - delay_us
        k_taken = (t - delay_us) // period
        lat, _, _ = ned_to_geodetic(*HOME, float(k_taken), 0.0, 0.0)
        assert s.lat_e7 == round(lat * 1e7)


def test_gps_delay_line_with_a_delay_of_three_periods():
    gps = Gps(np.random.default_rng(5), HOME, noise_m=0.0, delay_us=300_000, lock_time_s=0.0)
    times = [None if s is None else s.time_us for s in (gps.sample(k * 100_000, _truth()) for k in range(6))]
    assert times == [None, None, None, 0, 100_000, 200_000]


def test_gps_has_no_fix_before_lock_time():
    gps = Gps(np.random.default_rng(5), HOME, delay_us=0, lock_time_s=2.0)
    fixes = {}
    for k in range(30):
        t = k * 100_000
        s = gps.sample(t, _truth())
        fixes[t] = (s.fix_type, s.lat_e7, s.num_sats)
    assert all(v == (1, 0, 0) for t, v in fixes.items() if t < 2_000_000)
    assert all(v[0] == 3 and v[1] != 0 and v[2] == 12 for t, v in fixes.items() if t >= 2_000_000)


def test_gps_disabled_reports_no_fix():
    gps = Gps(np.random.default_rng(5), HOME, delay_us=0, lock_time_s=0.0)
    gps.enabled = False
    assert gps.sample(5_000_000, _truth()).fix_type == 1


# -- barometer -----------------------------------------------------------------------------
def test_barometer_at_home_reads_isa_pressure_within_its_noise():
    baro = Barometer(np.random.default_rng(11), HOME[2], noise_m=0.2)
    truth = _truth()
    samples = [baro.sample(k * 20_000, truth) for k in range(401)]
    samples = [s for s in samples if s is not None]
    assert len(samples) == 400  # 20 ms delay at 50 Hz: one period late
    p_isa = isa_pressure_pa(HOME[2])
    dp_dm = isa_pressure_pa(HOME[2]) - isa_pressure_pa(HOME[2] + 1.0)  # ~11.5 Pa per metre
    # every sample is within 5 sigma of noise plus the fixed part offset of ISA
    for s in samples:
        assert abs(s.pressure_pa - p_isa) < (abs(baro.offset_m) + 5 * 0.2) * dp_dm
    alts = np.array([isa_altitude_m(s.pressure_pa) for s in samples])
    # the mean altitude is home plus the part offset, to 4 standard errors
    assert abs(alts.mean() - (HOME[2] + baro.offset_m)) < 4 * 0.2 / math.sqrt(len(alts)) + 0.01
    # the scatter is the configured noise
    assert alts.std() == pytest.approx(0.2, rel=0.15)


def test_barometer_pressure_falls_when_climbing():
    baro = Barometer(np.random.default_rng(11), HOME[2], noise_m=0.0, delay_us=0)
    p0 = baro.sample(0, _truth()).pressure_pa
    p100 = baro.sample(20_000, _truth(pos=(0.0, 0.0, -100.0))).pressure_pa
    expected = isa_pressure_pa(HOME[2] + baro.offset_m) - isa_pressure_pa(HOME[2] + baro.offset_m + 100)
    assert p0 - p100 == pytest.approx(expected, abs=0.2)


# -- IMU -----------------------------------------------------------------------------------
def test_imu_mean_reading_is_truth_plus_its_bias():
    imu = Imu(np.random.default_rng(9))
    rates, f = (0.2, -0.1, 0.05), (0.3, -0.4, -9.5)
    truth = _truth(rates=rates, f=f)
    g = np.array([imu.sample(k * 2500, truth).gyro_frd_rads for k in range(2000)])
    a = np.array([imu.sample(k * 2500, truth).accel_frd_mps2 for k in range(2000)])
    np.testing.assert_allclose(g.mean(axis=0), np.add(rates, imu.gyro_bias), atol=2e-4)
    np.testing.assert_allclose(a.mean(axis=0), np.add(f, imu.accel_bias), atol=6e-3)


def test_magnetometer_sample_is_the_per_axis_quantiser_of_field_offset_and_noise_bit_for_bit():
    from autopilot.frames import euler_to_quat, rotate_ned_to_frd

    rng = np.random.default_rng(11)
    mag = Magnetometer(np.random.default_rng(7), noise_gauss=0.01)
    twin = np.random.default_rng(7)
    twin.normal(0.0, 0.005, 3)  # the offset draw, as the constructor takes it
    truth = Truth()
    for k in range(300):
        truth.q_ned_frd = euler_to_quat(*rng.uniform(-3.0, 3.0, 3))
        if k % 50 == 7:
            mag.field_ned_gauss = (2.5, 0.0, -2.5)  # off the part's +-1.88 G scale: clipped
        elif k % 50 == 8:
            mag.field_ned_gauss = (math.nan, 0.2, 0.4)  # a fault stays visible
        else:
            mag.field_ned_gauss = tuple(rng.uniform(-0.6, 0.6, 3))
        b = rotate_ned_to_frd(truth.q_ned_frd, mag.field_ned_gauss)
        n = twin.standard_normal(3)
        want = tuple(Magnetometer.FIELD_Q(bi + oi + 0.01 * float(ni)) for bi, oi, ni in zip(b, mag.offset, n))
        got = mag.sample(k * 20000, truth).field_frd_gauss
        assert str(got) == str(want)  # NaN included


def test_a_delayed_magnetometer_sample_comes_out_after_its_delay():
    mag = Magnetometer(np.random.default_rng(3), delay_us=40000)
    truth = Truth()
    assert mag.sample(0, truth) is None and mag.sample(20000, truth) is None
    assert mag.sample(40000, truth).time_us == 0


def _gps_as_first_written(gps, twin, err, now_us, truth):
    """The GPS solution as the first version formed it, on numpy scalars (the oracle)."""
    from autopilot.frames import ned_to_geodetic

    n = twin.standard_normal(6)
    a = gps._corr
    s = gps.noise_m * math.sqrt(1.0 - a * a)
    err[:] = [a * err[0] + s * n[0], a * err[1] + s * n[1], a * err[2] + 1.5 * s * n[2]]
    pn, pe, pd = truth.pos_ned_m
    lat, lon, alt = ned_to_geodetic(*gps.home, pn + err[0], pe + err[1], pd + err[2])
    locked = gps.enabled and now_us >= gps.lock_time_s * 1e6
    vel = tuple(round(vi + gps.vel_noise_mps * float(ni), 3) for vi, ni in zip(truth.vel_ned_mps, n[3:]))
    if not locked:
        return (now_us, 0, 0, 0, (0.0, 0.0, 0.0), 1, 0, 99.99, 99.99)
    e = max(gps.noise_m, 0.01)
    return (
        now_us,
        int(round(lat * 1e7)),
        int(round(lon * 1e7)),
        int(round(alt * 1000.0)),
        vel,
        3,
        12,
        e * 2.0,
        e * 3.0,
    )


def test_gps_solution_is_the_first_versions_on_numpy_scalars_bit_for_bit():
    rng = np.random.default_rng(4)
    gps = Gps(np.random.default_rng(9), HOME, noise_m=1.5, vel_noise_mps=0.3, delay_us=0, lock_time_s=1.0)
    twin, err = np.random.default_rng(9), [0.0, 0.0, 0.0]
    for k in range(400):
        truth = _truth()
        truth.pos_ned_m = tuple(rng.uniform(-3000.0, 3000.0, 3))
        truth.vel_ned_mps = tuple(rng.uniform(-30.0, 30.0, 3))
        if k == 250:
            gps.enabled = False  # SIM_GPS_DISABLE: no fix
        now = k * 100_000
        assert tuple(gps.sample(now, truth)) == _gps_as_first_written(gps, twin, err, now, truth)
