"""step_metrics against analytic first- and second-order step responses."""

from __future__ import annotations

import math

import pytest

from autopilot.analysis.metrics import step_metrics


def _first_order(tau, dt=1e-4, t_end=None, y0=0.0, y1=1.0, t0=0.0):
    t_end = t_end or 10 * tau
    n = round(t_end / dt)
    t = [t0 + k * dt for k in range(n + 1)]
    y = [y0 + (y1 - y0) * (1.0 - math.exp(-(ti - t0) / tau)) for ti in t]
    return t, y


def _second_order(zeta, wn, dt=1e-4, t_end=20.0):
    wd = wn * math.sqrt(1 - zeta * zeta)
    phi = math.acos(zeta)
    n = round(t_end / dt)
    t = [k * dt for k in range(n + 1)]
    y = [1.0 - math.exp(-zeta * wn * ti) * math.sin(wd * ti + phi) / math.sqrt(1 - zeta * zeta) for ti in t]
    return t, y


@pytest.mark.parametrize("tau", [0.05, 0.4, 2.0])
def test_first_order_rise_time_is_tau_ln9(tau):
    t, y = _first_order(tau, dt=tau / 2000)
    m = step_metrics(t, y, 0.0, 1.0)
    assert m.rise_s == pytest.approx(tau * math.log(9.0), rel=0.01)


@pytest.mark.parametrize("tau", [0.05, 0.4, 2.0])
def test_first_order_has_no_overshoot_and_settles_in_tau_ln20(tau):
    t, y = _first_order(tau, dt=tau / 2000)
    m = step_metrics(t, y, 0.0, 1.0)
    assert m.overshoot_pct == 0.0
    assert m.settling_s == pytest.approx(tau * math.log(20.0), rel=0.01)
    assert m.final == pytest.approx(1.0, abs=1e-4)


def test_band_sets_the_settling_criterion():
    t, y = _first_order(1.0, dt=5e-4)
    assert step_metrics(t, y, 0.0, 1.0, band=0.02).settling_s == pytest.approx(math.log(50.0), rel=0.01)


def test_downward_step_with_offset_and_late_start():
    t, y = _first_order(0.5, dt=2.5e-4, y0=10.0, y1=4.0, t0=3.0)
    m = step_metrics(t, y, 10.0, 4.0)
    assert m.rise_s == pytest.approx(0.5 * math.log(9.0), rel=0.01)
    assert m.settling_s == pytest.approx(0.5 * math.log(20.0), rel=0.01)  # measured from t[0]
    assert m.overshoot_pct == 0.0


@pytest.mark.parametrize("zeta", [0.2, 0.45, 0.7])
def test_second_order_overshoot_matches_the_analytic_value(zeta):
    t, y = _second_order(zeta, wn=3.0)
    m = step_metrics(t, y, 0.0, 1.0)
    expected_pct = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta))
    assert abs(m.overshoot_pct - expected_pct) < 0.5


def test_zero_step_or_mismatched_lengths_are_refused():
    with pytest.raises(ValueError):
        step_metrics([0.0, 1.0], [0.0, 1.0], 1.0, 1.0)
    with pytest.raises(ValueError):
        step_metrics([0.0, 1.0], [0.0], 0.0, 1.0)
    with pytest.raises(ValueError):
        step_metrics([], [], 0.0, 1.0)


def test_response_that_never_reaches_90_percent_has_nan_rise_time():
    t = [0.0, 1.0, 2.0, 3.0]
    y = [0.0, 0.3, 0.5, 0.6]
    assert math.isnan(step_metrics(t, y, 0.0, 1.0).rise_s)


def test_settling_time_on_a_coarse_grid_is_the_first_sample_back_inside_the_band():
    tau = 1.0
    t = [0.5 * k for k in range(21)]
    y = [1.0 - math.exp(-ti / tau) for ti in t]
    # y(2.5) = 0.918 is outside the 5 % band, y(3.0) = 0.950 is inside (continuous entry: ln 20 = 2.996 s);
    # 2.5 s is a time at which the response is demonstrably not settled
    assert abs(y[5] - 1.0) > 0.05 and abs(y[6] - 1.0) <= 0.05
    m = step_metrics(t, y, 0.0, 1.0)
    assert m.settling_s == 3.0
