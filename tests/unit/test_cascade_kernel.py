"""The quadcopter's compiled inner loop (autopilot/control/cascade_kernel.py) gives the Python
loop's bits, keeps the Python objects' meaning once swapped in, and is refused when it
differs in one bit."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from autopilot.airframe import plus_layout
from autopilot.control import cascade
from autopilot.control.pid import Pid
from autopilot.sitl.copter import SimVehicle
from autopilot.vehicles.copter import modes as md

numba = pytest.importorskip("numba")


@pytest.fixture(scope="module")
def kern():
    from plants.common import compiled

    return compiled.kernel("autopilot.control.cascade_kernel")


def test_kernel_agrees_with_the_python_loop_on_random_copters(kern):
    assert cascade.agrees(kern, plus_layout(0.25), cases=60, seed=7)


def _nudged(kern, where: str):
    """The kernel with one result moved by one ulp: the throttle or the first motor output."""

    def run(st, *args):
        thr = kern.cascade(st, *args)
        if where == "out":
            st[kern.OUT] = math.nextafter(st[kern.OUT], 2.0)
            return thr
        return math.nextafter(thr, 2.0)

    names = ("PID_N", "LIMITS", "RATE_T", "ACCEL_T", "OUT", "ANG_P", "VEL_Z_P", "GAINS_N")
    return SimpleNamespace(cascade=run, **{n: getattr(kern, n) for n in names})


@pytest.mark.parametrize("where", ["thr", "out"])
def test_a_kernel_one_bit_off_is_refused(kern, where, capsys):
    assert not cascade.agrees(_nudged(kern, where), plus_layout(0.25))
    v = SimVehicle(seed=1)
    assert not cascade.use_kernel(v.copter, _nudged(kern, where))
    assert "inner loop differs" in capsys.readouterr().err
    assert v.copter.inner_step is cascade.python_step


def _pid_state(c) -> list:
    fields = ("integrator", "target", "error", "derivative", "p_term", "d_term", "_reset_filter", "nan_rejects")
    pids = (c.pos.accel_pid_z, *c.att.rate_pids, c.pos.vel_pid_n, c.pos.vel_pid_e)
    lim = c.mixer.limits
    return [getattr(p, f) for p in pids for f in fields] + [
        lim.roll_pitch,
        lim.yaw,
        lim.throttle_lower,
        lim.throttle_upper,
        c.mixer.nan_rejects,
        c.mixer._last_throttle,
        c.att.rate_target,
        c.pos.vel_target_ned,
        c.pos.accel_target_ned,
        c.throttle_out,
    ]


def _same(plain, swapped) -> None:
    assert swapped.sched.time_us == plain.sched.time_us
    assert swapped.x == plain.x
    assert swapped.copter.est == plain.copter.est
    assert swapped.copter.outputs == plain.copter.outputs
    assert _pid_state(swapped.copter) == _pid_state(plain.copter)
    assert [type(v) for v in _pid_state(swapped.copter)] == [type(v) for v in _pid_state(plain.copter)]


def test_kernel_swapped_in_mid_flight_flies_every_phase_bit_for_bit(kern, monkeypatch):
    """Takeoff, a leg, STABILIZE on pilot throttle, the LQR and back (the bumpless transfer
    writes the integrators), a gain change, LAND and the disarm's resets: every state of
    the PIDs, mixer and plant equal to the Python loop's after each phase."""
    monkeypatch.delenv("MAVSITL_JIT", raising=False)
    plain, swapped = SimVehicle(seed=5), SimVehicle(seed=5)
    for v in (plain, swapped):
        s = v.copter
        v.run_until(lambda s=s: s.est.position_ok, 60)
        assert s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0
        s.takeoff(8.0)
        v.run_for(1.0)
    assert swapped.copter.inner_step is cascade.python_step
    assert cascade.use_kernel(swapped.copter, kern)
    assert cascade.use_kernel(swapped.copter, kern)  # twice: still the one swap
    rll_p, accz_i = plain.copter.params["ATC_RAT_RLL_P"], plain.copter.params["PSC_ACCZ_I"]
    phases = [
        (lambda s: None, 4.0),
        (lambda s: s.guided_position(15.0, -5.0, -8.0), 6.0),
        (lambda s: (s.set_rc([1500, 1450, 1580, 1530], s.now_us), s.set_mode(md.STABILIZE)), 0.5),
        (lambda s: s.set_rc([1500, 1500, 1560, 1500], s.now_us), 1.0),
        (lambda s: s.set_role("GUIDED"), 2.0),
        (lambda s: s.params.set("CTRL_TYPE", 1), 2.0),
        (lambda s: s.params.set("CTRL_TYPE", 0), 2.0),
        (lambda s: (s.params.set("ATC_RAT_RLL_P", 0.2), s.params.set("PSC_ACCZ_I", 1.4)), 2.0),
        (lambda s: (s.params.set("ATC_RAT_RLL_P", rll_p), s.params.set("PSC_ACCZ_I", accz_i)), 1.0),
        (lambda s: s.set_role("LAND"), 35.0),
    ]
    for act, seconds in phases:
        for v in (plain, swapped):
            act(v.copter)
            v.run_for(seconds)
        _same(plain, swapped)
    assert swapped.copter.inner_step.__name__ == "step"  # the kernel flew
    assert type(swapped.copter.att.rate_pids[0]) is cascade.ArrayPid
    assert type(plain.copter.att.rate_pids[0]) is Pid
    assert not swapped.copter.armed and plain.copter.law == "idle"  # landed and disarmed
    assert swapped.copter.mixer.nan_rejects == 0
