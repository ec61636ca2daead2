"""Start-up defers what the first HEARTBEAT does not need (filterpy, python-control and the
LQR design) without changing what the vehicle does."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import threading

import pytest

from autopilot.control.deferred import Deferred
from autopilot.sitl.copter import SimVehicle


def test_deferred_builds_once_on_first_attribute_and_reset_before_is_a_no_op():
    built = []

    class Thing:
        value = 3

        def reset(self):
            built.append("reset")

    d = Deferred(lambda: built.append("build") or Thing())
    d.reset()
    assert built == [] and not d.built
    assert d.value == 3 and d.value == 3
    d.reset()
    assert built == ["build", "reset"]


def test_deferred_build_error_propagates_and_a_later_call_tries_again():
    calls = []

    def build():
        calls.append(1)
        if len(calls) == 1:
            raise ValueError("refused")
        return 7

    d = Deferred(build)
    with pytest.raises(ValueError, match="refused"):
        d.get()
    assert not d.built
    assert d.get() == 7 and len(calls) == 2


def test_building_a_quadcopter_imports_neither_filterpy_nor_python_control_nor_numba():
    code = (
        "import sys\nfrom autopilot.sitl.copter import SimVehicle\nv = SimVehicle(seed=1)\n"
        "v.run_for(0.5)\nprint(sorted(m for m in ('filterpy', 'control', 'scipy', 'matplotlib', 'numba') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def _lqr_flight(eager: bool) -> list:
    v = SimVehicle(seed=4, extra_params={"CTRL_TYPE": 1})
    if eager:
        v.copter.lqr.get()
        v.warm_up()
    c = v.copter
    assert v.run_until(lambda: c.est.position_ok, 60)
    assert c.set_role("GUIDED")[0] == 0 and c.arm()[0] == 0
    assert c.takeoff(5.0)[0] == 0
    track = []
    for _ in range(40):
        v.run_for(0.25)
        track.append((tuple(v.x), c.law))
    return track


def test_lqr_designed_at_start_or_on_first_use_flies_bit_identically():
    eager, lazy = _lqr_flight(True), _lqr_flight(False)
    assert eager == lazy
    assert "lqr" in {law for _, law in lazy}  # the LQR did fly
    assert lazy[-1][0][2] < -3.0  # and climbed towards 5 m


@pytest.mark.parametrize(
    ("speedup", "compiled", "when_behind"),
    [(0.0, True, True), (10.0, False, True), (4.0, False, True), (1.0, False, False), (2.5, False, False)],
)
def test_warm_up_thread_compiles_the_physics_only_for_fast_runs(speedup, compiled, when_behind):
    """The CLI's warm-up (Runner._warm_up): the deferred work first, then the compiled step
    at once when the run is unpaced; at COMPILE_MIN_SPEEDUP or more only once the loop has
    flown BEHIND_SIM_S behind its pace (Pacer.overruns), never on a slower pace (a fake
    vehicle records it)."""
    from autopilot.sitl.runner import BEHIND_SIM_S, PACE_HZ, Runner, RunOptions

    calls = []
    done = threading.Event()

    class Vehicle:
        def warm_up(self):
            calls.append("warm_up")

        def use_compiled_physics(self):
            calls.append("compiled")
            done.set()
            return True

    class Pacer:
        overruns = 7  # overruns before the warm-up ends do not count

    runner = Runner(Vehicle(), server=None, pacer=Pacer(), options=RunOptions(speedup=speedup))
    runner._warm_up()
    assert calls == (["warm_up", "compiled"] if compiled else ["warm_up"])
    if compiled:
        return
    Pacer.overruns += int(BEHIND_SIM_S * PACE_HZ) - 1  # a moment's lag short of the threshold
    runner._compile_if_behind()
    assert calls == ["warm_up"]
    Pacer.overruns += 1
    runner._compile_if_behind()
    assert done.wait(10.0 if when_behind else 0.0) == when_behind
    assert calls == (["warm_up", "compiled"] if when_behind else ["warm_up"])
    runner._compile_if_behind()  # once only
    assert calls.count("compiled") == (1 if when_behind else 0)


HEAVY = ("filterpy", "control", "scipy.signal", "scipy.optimize", "matplotlib", "numba")


def _modules_after_build(cls_path: str, env: dict) -> list[str]:
    module, _, name = cls_path.partition(":")
    code = (
        f"import sys\nfrom {module} import {name}\nv = {name}(seed=1)\nv.run_for(0.5)\n"
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    return ast.literal_eval(out.stdout.strip())


@pytest.mark.parametrize(
    "cls_path",
    [
        "autopilot.sitl.airship:AirshipVehicle",
        "autopilot.sitl.b747:B747Vehicle",
        "autopilot.sitl.b747:B747ConsistentVehicle",
        "autopilot.sitl.dora:DoraVehicle",
    ],
)
def test_building_a_designed_vehicle_imports_no_python_control_filterpy_or_scipy_signal(cls_path, tmp_path):
    """The airship, DORA and the 747 design their laws when built (LQR, observers, Kalman) on
    scipy.linalg alone. DORA's pole-placement observer needs scipy.signal the first time only:
    the gain is memoised on disk by its inputs (autopilot.control.design_cache)."""
    env = {**os.environ, "MAVSITL_CACHE_DIR": str(tmp_path)}
    first = _modules_after_build(cls_path, env)
    if "dora" in cls_path:
        assert "scipy.signal" in first and "control" not in first  # the placement computed, once
        assert len(list(tmp_path.glob("place-yt-*.npy"))) == 1
    else:
        assert first == []
    assert _modules_after_build(cls_path, env) == []
