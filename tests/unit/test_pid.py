"""AC_PID-style controller: P, clamped integrator, anti-windup, NaN guard, no derivative
kick after reset, derivative filter, lowpass_alpha."""

from __future__ import annotations

import math

import pytest

from autopilot.control.pid import Pid, PidGains, lowpass_alpha

DT = 0.0025


def test_p_only_output_is_p_times_error():
    pid = Pid(PidGains(p=2.5))
    for target, meas in ((3.0, 1.0), (-1.0, 0.5), (0.2, 0.2), (10.0, -4.0)):
        assert pid.update(target, meas, DT) == pytest.approx(2.5 * (target - meas), abs=1e-12)
        assert pid.integrator == 0.0


def test_integrator_accumulates_i_times_error_times_dt():
    pid = Pid(PidGains(p=0.0, i=0.5, imax=10.0))
    for _ in range(40):
        out = pid.update(2.0, 0.0, DT)
    assert pid.integrator == pytest.approx(40 * 0.5 * 2.0 * DT, rel=1e-12)
    assert out == pytest.approx(pid.integrator)
    for _ in range(10):
        pid.update(-1.0, 0.0, DT)
    assert pid.integrator == pytest.approx((40 * 1.0 - 10 * 0.5) * DT, rel=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_integrator_is_clamped_to_imax(sign):
    pid = Pid(PidGains(p=0.0, i=10.0, imax=0.3))
    for _ in range(1000):
        pid.update(sign * 5.0, 0.0, DT)
    assert pid.integrator == sign * 0.3


def test_limit_stops_integrator_growing_but_lets_it_shrink():
    pid = Pid(PidGains(p=0.0, i=1.0, imax=10.0))
    pid.set_integrator(0.2)
    pid.update(0.0, 0.0, DT)  # seed filters
    for _ in range(100):
        pid.update(1.0, 0.0, DT, limit=True)  # same sign as integrator: frozen
    assert pid.integrator == 0.2
    for _ in range(20):
        pid.update(-1.0, 0.0, DT, limit=True)  # opposite sign: shrinks
    assert pid.integrator == pytest.approx(0.2 - 20 * DT, rel=1e-12)
    # negative integrator with negative error is frozen too
    pid.set_integrator(-0.4)
    for _ in range(50):
        pid.update(-3.0, 0.0, DT, limit=True)
    assert pid.integrator == -0.4


def test_limit_with_zero_integrator_does_not_wind_up_either_way():
    pid = Pid(PidGains(p=0.0, i=1.0, imax=10.0))
    for e in (1.0, -1.0) * 20:
        pid.update(e, 0.0, DT, limit=True)
    assert pid.integrator == 0.0


@pytest.mark.parametrize(
    "target, meas, dt",
    [
        (math.nan, 0.0, DT),
        (0.0, math.nan, DT),
        (math.inf, 0.0, DT),
        (1.0, -math.inf, DT),
        (1.0, 0.0, 0.0),
    ],
)
def test_non_finite_input_returns_zero_and_leaves_integrator_unchanged(target, meas, dt):
    pid = Pid(PidGains(p=1.0, i=1.0, d=0.1, imax=5.0))
    for _ in range(10):
        pid.update(1.0, 0.0, DT)
    before = pid.integrator
    assert before > 0.0
    assert pid.update(target, meas, dt) == 0.0
    assert pid.integrator == before
    assert pid.nan_rejects == 1
    # the next good sample continues from where it was: no derivative jump
    out = pid.update(1.0, 0.0, DT)
    assert out == pytest.approx(1.0 + before + 1.0 * DT, rel=1e-9)


def test_first_update_after_reset_has_no_derivative_kick():
    gains = PidGains(p=1.0, d=0.5)
    pid = Pid(gains)
    for _ in range(5):
        pid.update(0.0, 0.0, DT)
    pid.reset()
    out = pid.update(10.0, 0.0, DT)  # error jumps 0 -> 10
    assert pid.d_term == 0.0
    assert out == pytest.approx(10.0)
    # without the reset, the same jump gives a derivative of 10 / dt
    other = Pid(gains)
    for _ in range(5):
        other.update(0.0, 0.0, DT)
    other.update(10.0, 0.0, DT)
    assert other.d_term == pytest.approx(0.5 * 10.0 / DT)


def test_reset_zeroes_the_integrator():
    pid = Pid(PidGains(p=0.0, i=1.0, imax=1.0))
    for _ in range(10):
        pid.update(1.0, 0.0, DT)
    pid.reset()
    assert pid.integrator == 0.0


def test_filtered_derivative_of_a_ramp_converges_to_its_slope():
    slope = 3.0
    pid = Pid(PidGains(p=0.0, d=1.0, fltd_hz=20.0))
    a = lowpass_alpha(20.0, DT)
    pid.update(0.0, 0.0, DT)
    pid.update(slope * DT, 0.0, DT)
    assert pid.derivative == pytest.approx(a * slope, rel=1e-9)  # filtered, not the raw slope
    assert pid.derivative < 0.5 * slope
    for k in range(2, 400):  # 1 s
        out = pid.update(slope * k * DT, 0.0, DT)
    assert out == pytest.approx(slope, rel=1e-9)


def test_target_filter_smooths_a_step_and_ff_uses_the_filtered_target():
    pid = Pid(PidGains(p=1.0, ff=2.0, fltt_hz=10.0))
    pid.update(0.0, 0.0, DT)
    pid.update(1.0, 0.0, DT)
    a = lowpass_alpha(10.0, DT)
    assert pid.target == pytest.approx(a)
    assert pid.ff() == pytest.approx(2.0 * a)


def test_set_gains_clamps_integrator_to_new_imax():
    pid = Pid(PidGains(p=0.0, i=1.0, imax=1.0))
    pid.set_integrator(-0.9)
    pid.set_gains(PidGains(p=0.0, i=1.0, imax=0.25))
    assert pid.integrator == -0.25


def test_lowpass_alpha_formula_and_zero_cutoff():
    for f, dt in ((20.0, 0.0025), (1.0, 0.01), (200.0, 1e-4)):
        assert lowpass_alpha(f, dt) == pytest.approx(dt / (dt + 1.0 / (2 * math.pi * f)), rel=1e-15)
    assert lowpass_alpha(20.0, 0.0025) == pytest.approx(0.23905, rel=1e-4)
    assert lowpass_alpha(0.0, 0.0025) == 1.0
    assert lowpass_alpha(10.0, 0.0) == 1.0


def test_from_params_reads_an_ac_pid_group():
    g = PidGains.from_params(
        {"P": 1.0, "I": 2.0, "D": 3.0, "FF": 4.0, "IMAX": 5.0, "FLTT": 6.0, "FLTE": 7.0, "FLTD": 8.0}
    )
    assert g == PidGains(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0)
