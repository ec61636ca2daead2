"""The seed's sensor models (seed 001 §5, digest §6 and §9 checks 3, 4, 18): 12-bit GPS fixes,
8-bit compass with N(0, 0.1^2) noise, and the GPS statistics against Tab.2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plants.dora.sensors import GPS_SIGMA_M, DoraCompass, DoraGps

# seed 001 Tab.2 (L284-291), model column; field runs for the range
TAB2_MODEL_SIGMA = (2.7706, 4.7238)  # lon (east), lat (north)
TAB2_MODEL_MEAN = (1.0273, -3.8646)
TAB2_FIELD_SIGMA = ((2.1053, 1.9405), (6.7238, 3.1461))


def test_gps_fix_is_quantised_to_12_bits_over_the_stated_span():
    g = DoraGps(np.random.default_rng(1))
    assert g.quant.bits == 12 and g.quant.lsb == pytest.approx(0.5)
    for _ in range(200):
        for v in g.sample(12.34, -56.78):
            level = (v + 1024.0) / 0.5
            assert level == pytest.approx(round(level), abs=1e-9)
            assert 0 <= round(level) <= 4095
    # outside the span the fix clips at the last level
    n, e = DoraGps(np.random.default_rng(2)).sample(5000.0, -5000.0)
    assert n == pytest.approx(1024.0 - 0.5) and e == -1024.0


def test_gps_sigma_is_the_budget_without_the_clock():
    # Eq.34 drops the clock: sqrt(7.0^2 + 3.6^2 + 0.7^2 + 1.5^2) / sqrt(2) per axis
    assert GPS_SIGMA_M == pytest.approx(5.688, abs=1e-3)
    assert DoraGps(np.random.default_rng(0)).sigma_m == pytest.approx(GPS_SIGMA_M)


def _static_windows(n_windows: int, seconds: int):
    means, sds = [], []
    for s in np.random.SeedSequence(7).spawn(n_windows):
        g = DoraGps(np.random.default_rng(s))
        fix = np.array([g.sample(0.0, 0.0) for _ in range(seconds)])  # one fix per second
        means.append(fix.mean(axis=0))
        sds.append(fix.std(axis=0))
    return np.array(means), np.array(sds)


def test_static_gps_statistics_against_the_model_and_table_2():
    """40 static 10-minute runs (the seed's validation used runs of that kind).

    Against the model's own construction (tight): the pooled sigma per axis is the budget's
    5.69 m, and the within-run sigma is the multipath term's 1.5 / sqrt(2) = 1.06 m (the other
    terms have correlation times of hours, a bias over 10 min). 15 %: 40 runs of an error that
    is nearly a constant per run estimate a sigma to about 1 / sqrt(2 * 40) = 11 %.

    Against Tab.2 (the documented residual, docs/dora.md): the pooled sigma is 1.0-1.3 x the
    Tab.2 model sigma on latitude and 1.6-2.0 x on longitude (our error is split equally over
    north and east); the within-run sigma is 0.18-0.27 x (north) and 0.30-0.46 x (east) of it."""
    means, sds = _static_windows(40, 600)
    pooled = np.sqrt((means**2).mean(axis=0) + (sds**2).mean(axis=0))  # (north, east)
    within = np.median(sds, axis=0)
    for axis in (0, 1):
        assert pooled[axis] == pytest.approx(GPS_SIGMA_M, rel=0.15)
        assert within[axis] == pytest.approx(1.5 / math.sqrt(2.0), rel=0.15)
    # north <-> latitude (Tab.2 index 1), east <-> longitude (index 0)
    assert 1.0 < pooled[0] / TAB2_MODEL_SIGMA[1] < 1.3
    assert 1.6 < pooled[1] / TAB2_MODEL_SIGMA[0] < 2.0
    assert 0.18 < within[0] / TAB2_MODEL_SIGMA[1] < 0.27
    assert 0.30 < within[1] / TAB2_MODEL_SIGMA[0] < 0.46
    # the run means carry the slow terms: RMS of the same size as the pooled sigma
    rms_mean = np.sqrt((means**2).mean(axis=0))
    assert np.all(rms_mean / pooled > 0.9)
    for axis, tab in ((0, 1), (1, 0)):
        assert all(within[axis] < f for f in TAB2_FIELD_SIGMA[tab])


def test_white_gps_has_independent_fixes_of_the_same_sigma():
    g = DoraGps(np.random.default_rng(3), white=True)
    fix = np.array([g.sample(0.0, 0.0) for _ in range(4000)])
    assert fix.std(axis=0) == pytest.approx([GPS_SIGMA_M, GPS_SIGMA_M], rel=0.06)
    lag1 = np.corrcoef(fix[:-1, 0], fix[1:, 0])[0, 1]
    assert abs(lag1) < 0.06


def test_compass_noise_and_8_bit_quantisation():
    c = DoraCompass(np.random.default_rng(4))
    lsb = 2 * math.pi / 256
    assert c.quant.lsb == pytest.approx(lsb)
    psi = 0.3
    s = np.array([c.sample(psi) for _ in range(20000)])
    levels = (s + math.pi) / lsb
    assert np.allclose(levels, np.round(levels), atol=1e-9)
    # N(0, 0.1^2) plus the quantiser's lsb^2 / 12
    assert np.std(s - psi) == pytest.approx(math.sqrt(0.1**2 + lsb**2 / 12), rel=0.03)
    assert abs(np.mean(s - psi)) < 0.003


def test_compass_wraps_instead_of_clipping_at_north_south():
    c = DoraCompass(np.random.default_rng(5), sigma_rad=0.0)
    assert c.sample(math.pi - 1e-4) == pytest.approx(-math.pi)
    assert c.sample(-math.pi + 1e-4) == pytest.approx(-math.pi)
    assert c.sample(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


def test_same_seed_same_samples():
    a = DoraGps(np.random.default_rng(9))
    b = DoraGps(np.random.default_rng(9))
    assert [a.sample(1.0, 2.0) for _ in range(50)] == [b.sample(1.0, 2.0) for _ in range(50)]
