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
