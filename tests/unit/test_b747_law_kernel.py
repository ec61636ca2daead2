"""The compiled 747 state-feedback tick (autopilot/vehicles/b747/law_kernel.py) against the
Python LateralController tick: the same surfaces, reference state and observer estimate, bit
for bit."""

from __future__ import annotations

import pytest
from support import compiled_kernel_or_skip

from autopilot.sitl.vehicles import vehicle_class
from autopilot.vehicles.b747.params import CTRL_PID, CTRL_PP


@pytest.fixture(scope="module")
def kernel():
    return compiled_kernel_or_skip("autopilot.vehicles.b747.law_kernel")


@pytest.mark.parametrize("plant", ["b747", "b747-consistent"])
@pytest.mark.parametrize("law", [1, CTRL_PP])
@pytest.mark.parametrize("ref_wn", [0.0, 0.6])
def test_compiled_tick_equals_the_python_one(kernel, plant, law, ref_wn):
    v = vehicle_class(plant)(seed=2)
    v.prepare()
    v.params.set("CTRL_TYPE", law)
    v.params.set("B7_REF_WN", ref_wn)
    assert kernel.agrees(v.stack.ctl, n=300, seed=law)


def test_a_redesign_is_checked_again_and_the_pid_law_never_uses_it(kernel):
    v = vehicle_class("b747")(seed=2)
    v.prepare()
    ctl = v.stack.ctl
    assert ctl.use_compiled(kernel) and ctl.fast is kernel.fast_update
    v.params.set("CTRL_TYPE", CTRL_PP)
    assert ctl.fast is kernel.fast_update
    calls = []
    ctl.fast = lambda *a: calls.append(a) or (0.0, 0.0)
    v.params.set("CTRL_TYPE", CTRL_PID)  # a redesign: checked, so the real kernel again
    assert ctl.fast is kernel.fast_update
    ctl.fast = lambda *a: calls.append(a) or (0.0, 0.0)
    ctl.update(ctl.estimate(), 0.01, ctl.dt)
    assert not calls  # the cascade flies PID ticks
    ctl.check_fast = lambda c: None  # a check that fails
    v.params.set("CTRL_TYPE", 1)
    assert ctl.fast is None
