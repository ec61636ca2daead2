"""The compiled DORA observer step (autopilot/vehicles/dora/observer_kernel.py) against the
Python DoraEstimator.update: the same observer states, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support import compiled_kernel_or_skip

from autopilot.sitl.vehicles import vehicle_class
from autopilot.vehicles.dora.estimation import DoraEstimator


@pytest.fixture(scope="module")
def kernel():
    return compiled_kernel_or_skip("autopilot.vehicles.dora.observer_kernel")


@pytest.fixture(scope="module")
def dora():
    v = vehicle_class("dora")(seed=3)
    v.prepare()
    return v


@pytest.mark.parametrize("config", [1, 2, 3])
def test_compiled_step_equals_the_python_one_on_every_configuration(kernel, dora, config):
    assert kernel.agrees(DoraEstimator(dora.stack.d, config), n=400, seed=config)


def test_a_flight_of_steps_stays_equal(kernel, dora):
    slow, fast = DoraEstimator(dora.stack.d, 3), DoraEstimator(dora.stack.d, 3)
    fast.fast = kernel.fast_update
    rng = np.random.default_rng(2)
    x = y = psi = 0.0
    for k in range(1500):
        x, y, psi = x + 0.05 + rng.normal() * 0.01, y + rng.normal() * 0.01, psi + 0.003
        gps = (x + rng.normal() * 0.5, y + rng.normal() * 0.5)
        psi_m = psi + rng.normal() * 0.02
        if k == 700:
            gps = (math.nan, gps[1])  # a bad sample: the Python step's fallback, both ways
        u = (10.0 + rng.normal(), 9.0 + rng.normal())
        slow.update(gps, psi_m, u, 0.1)
        fast.update(gps, psi_m, u, 0.1)
        assert slow.state() == fast.state()
        assert slow.first.state() == fast.first.state() and slow.disturbance.tolist() == fast.disturbance.tolist()
    assert slow.state()[0] > 50.0  # it followed the track


def test_a_redesign_checks_its_new_estimator_before_it_uses_the_kernel(kernel):
    v = vehicle_class("dora")(seed=3)
    v.prepare()
    assert kernel.use_compiled(v.stack)
    assert v.stack.estr.fast is kernel.fast_update
    assert v.params.set("EST_TYPE", 2)
    assert v.stack.estr.config == 2 and v.stack.estr.fast is kernel.fast_update
    v.stack.check_observer = lambda est: None  # a check that fails
    assert v.params.set("EST_TYPE", 1)
    assert v.stack.estr.fast is None


# -- the LQR branch fused with the estimator step (observer_kernel.fast_lqr) ------------------
@pytest.mark.parametrize("config", [1, 2, 3])
@pytest.mark.parametrize("feedforward", [0, 1])
def test_fused_lqr_step_equals_the_python_branch(kernel, config, feedforward):
    v = vehicle_class("dora")(seed=3)
    v.prepare()
    v.params.set("EST_TYPE", config)
    v.params.set("DLQ_FF", feedforward)
    assert v.stack.estr.config == config and (v.stack.lqr.B_ff is not None) == bool(feedforward)
    assert kernel.agrees_lqr(v.stack, n=300, seed=config)


def test_the_fused_check_can_fail(kernel, dora, monkeypatch):
    """The check compares real numbers: a kernel mixing with another yaw reserve is refused."""
    monkeypatch.setattr(kernel.laws, "YAW_RESERVE", 0.31)
    assert not kernel.agrees_lqr(dora.stack, n=100)
    assert kernel.checked_lqr(dora.stack, 100) is None


def _hold_in_wind(v, seconds: float) -> None:
    s = v.stack
    v.params.set("SIM_WIND_SPD", 3.0)
    v.params.set("SIM_WIND_DIR", 40.0)
    v.run_until(lambda: s.est.position_ok, 60)
    assert s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0
    s.takeoff(10.0)
    v.run_for(seconds)


def test_a_wind_hold_on_the_fused_lqr_is_the_python_flight(kernel):
    """Swapped in mid-flight, the fused step flies the LQR hold (it is used, every tick of
    the law) and leaves state, estimate and outputs bit for bit as the Python flight's."""
    plain, swapped = vehicle_class("dora")(seed=5), vehicle_class("dora")(seed=5)
    for v in (plain, swapped):
        v.prepare()
    _hold_in_wind(plain, 12.0)
    _hold_in_wind(swapped, 2.0)
    assert kernel.use_compiled(swapped.stack)
    calls, fused = [], swapped.stack.fast_lqr
    swapped.stack.fast_lqr = lambda s, e: calls.append(s.law) or fused(s, e)
    swapped.run_for(10.0)
    assert len(calls) >= 900 and set(calls) == {"lqr"}
    assert swapped.x == plain.x and swapped.stack.est == plain.stack.est
    assert swapped.stack.outputs == plain.stack.outputs and swapped.stack.thrust == plain.stack.thrust
    assert swapped.stack.estr.disturbance.tolist() == plain.stack.estr.disturbance.tolist()
    assert abs(plain.stack.estr.disturbance[0]) > 1e-3  # the wind is felt


def test_a_redesign_checks_its_new_law_before_it_uses_the_fused_step(kernel):
    v = vehicle_class("dora")(seed=3)
    v.prepare()
    assert kernel.use_compiled(v.stack) and v.stack.fast_lqr is kernel.fast_lqr
    k0 = v.stack.lqr.K
    v.params.set("DLQ_R", 2.0 * v.params["DLQ_R"])
    assert v.stack.lqr.K is not k0 and v.stack.fast_lqr is kernel.fast_lqr
    v.stack.check_lqr = lambda stack: None  # a check that fails
    v.params.set("DLQ_FF", 0)
    assert v.stack.lqr.B_ff is None and v.stack.fast_lqr is None
