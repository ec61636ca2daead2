"""The numba-compiled physics steps of the airship, DORA and the 747 (plants/<plant>/kernel.py):
swapped in mid flight they leave the flight bit for bit as the pure-Python one, MAVSITL_JIT=0
keeps Python, and a kernel that differs is refused."""

from __future__ import annotations

import math

import pytest

from autopilot.sitl.vehicles import vehicle_class
from plants.common import compiled

VEHICLES = ("airship", "dora", "b747", "b747-consistent")


def _fly(v, seconds: float) -> None:
    s = v.stack
    v.run_until(lambda: s.est.position_ok, 60)
    assert s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0
    s.takeoff(10.0)
    v.run_for(seconds)


@pytest.mark.parametrize("plant", VEHICLES)
def test_compiled_step_swapped_in_mid_flight_leaves_the_flight_bit_identical(plant, monkeypatch):
    pytest.importorskip("numba")
    monkeypatch.delenv("MAVSITL_JIT", raising=False)
    cls = vehicle_class(plant)
    plain, swapped = cls(seed=4), cls(seed=4)
    for v in (plain, swapped):
        v.prepare()
        v.warm_up()
    _fly(plain, 4.0)
    _fly(swapped, 1.0)
    assert "step" not in vars(swapped.plant)  # nothing compiled at construction
    assert swapped.use_compiled_physics()
    assert "step" in vars(swapped.plant)
    swapped.run_for(3.0)
    assert swapped.sched.time_us == plain.sched.time_us
    assert swapped.x == plain.x and plain.x != plain.plant.initial_state()
    assert swapped.stack.est == plain.stack.est
    assert swapped.stack.outputs == plain.stack.outputs


@pytest.mark.parametrize("plant", VEHICLES)
def test_compiled_step_is_never_used_with_jit_0(plant, monkeypatch):
    monkeypatch.setenv("MAVSITL_JIT", "0")
    v = vehicle_class(plant)(seed=1)
    assert not v.use_compiled_physics()
    assert "step" not in vars(v.plant)


def test_a_kernel_that_differs_in_the_last_bit_is_refused(capsys):
    slow = lambda x: [x * 3.0]  # noqa: E731
    fast = lambda x: [math.nextafter(x * 3.0, 9.0) if x > 0.5 else x * 3.0]  # noqa: E731
    assert compiled.checked(slow, slow, [(0.1,), (0.9,)], "step")
    assert not compiled.checked(fast, slow, [(0.1,), (0.9,)], "step")
    assert "differs" in capsys.readouterr().err
