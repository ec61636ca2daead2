"""The hot paths written for speed do the same floating-point operations in the same order
as the plain forms they replace, so they give bit-identical results (compared with ==)."""

from __future__ import annotations

import math
import random

import pytest

from autopilot.sitl.vehicles import vehicle_class
from plants.common import compiled
from plants.copter.model import Quadcopter


def _random_state(rng: random.Random) -> list[float]:
    x = [rng.uniform(-5.0, 5.0) for _ in range(17)]
    x[2] = rng.choice([rng.uniform(-20.0, -1e-9), 0.0, rng.uniform(0.0, 0.01)])
    if rng.random() < 0.3:
        x[5] = abs(x[5])  # sinking into the ground
    n = math.sqrt(sum(v * v for v in x[6:10]))
    x[6:10] = [v / n for v in x[6:10]]
    x[13:17] = [rng.choice([0.0, rng.uniform(0.0, 2600.0)]) for _ in range(4)]
    return x


def _plain_step(q: Quadcopter, x, u, dt):
    """RK4 over the closure derivative with the motor lag as lists, then constrain()."""
    wc = q._speed_commands(u)
    tau = q.params.motor_tau_s
    ah, a1 = math.exp(-0.5 * dt / tau), math.exp(-dt / tau)
    w0 = x[13:17]
    wh = [c + (w - c) * ah for w, c in zip(w0, wc)]
    w1 = [c + (w - c) * a1 for w, c in zip(w0, wc)]
    xn = q._rk4(x, w0, wh, w1, u, dt)
    xn.extend(w1)
    return q.constrain(xn)


def test_fused_quadcopter_step_is_bit_identical_to_rk4_plus_constrain():
    rng = random.Random(20261217)
    q = Quadcopter()
    for _ in range(3000):
        x = _random_state(rng)
        u = [rng.choice([0.0, rng.uniform(0.0, 1.0), 1.0]) for _ in range(4)]
        u += [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-1.0, 1.0)]
        dt = rng.choice([1 / 1200, 1 / 400, 0.01])
        assert q.step(0.0, list(x), u, dt) == _plain_step(q, list(x), u, dt)


def test_fused_step_tracks_the_plain_step_over_a_long_flight_exactly():
    q = Quadcopter()
    xa = q.initial_state(0.3)
    xb = list(xa)
    for k in range(6000):  # 5 s: lift-off, climb and tumble back down
        u = [0.5 + 0.2 * math.sin(k / 90.0 + j) for j in range(4)] + [1.0, 0.5, 0.1]
        xa = q.step(0.0, xa, u, 1 / 1200)
        xb = _plain_step(q, xb, u, 1 / 1200)
        assert xa == xb
    assert xa[2] < -0.1 or xa[13] > 0.0  # it did fly


def test_specific_force_is_the_derivative_rotated_into_the_body():
    rng = random.Random(7)
    q = Quadcopter()
    g = q.params.gravity_mps2
    for _ in range(3000):
        x = _random_state(rng)
        u = [rng.uniform(0.0, 1.0) for _ in range(4)] + [rng.uniform(-5.0, 5.0) for _ in range(3)]
        d = q.derivatives(0.0, x, u)
        qw, qx, qy, qz = x[6:10]
        fn, fe, fd = d[3], d[4], d[5] - g
        want = (
            (1 - 2 * (qy * qy + qz * qz)) * fn + 2 * (qx * qy + qw * qz) * fe + 2 * (qx * qz - qw * qy) * fd,
            2 * (qx * qy - qw * qz) * fn + (1 - 2 * (qx * qx + qz * qz)) * fe + 2 * (qy * qz + qw * qx) * fd,
            2 * (qx * qz + qw * qy) * fn + 2 * (qy * qz - qw * qx) * fe + (1 - 2 * (qx * qx + qy * qy)) * fd,
        )
        assert q.specific_force_frd(x, u) == want


def test_compiled_step_when_asked_for_is_bit_identical(monkeypatch, tmp_path):
    """MAVSITL_JIT=1 (only where numba is installed; the fallback without it is pure Python)."""
    pytest.importorskip("numba")
    monkeypatch.setenv("MAVSITL_JIT", "1")
    monkeypatch.setenv("MAVSITL_JIT_DIR", str(tmp_path))
    q = Quadcopter()
    monkeypatch.delenv("MAVSITL_JIT")
    plain = Quadcopter()
    assert q._step_lag is not plain._step_lag and q._step_lag.__name__ == "compiled_step"
    assert "step" in vars(q) and "step" not in vars(plain)  # the whole step in one compiled call
    rng = random.Random(3)
    for _ in range(2000):
        x = _random_state(rng)
        u = [rng.uniform(0.0, 1.0) for _ in range(4)] + [rng.uniform(-5.0, 5.0) for _ in range(3)]
        for i in range(rng.randrange(5)):  # command edge cases
            u[i] = rng.choice([0.0, -0.2, 1.0, 1.5, math.nan])
        dt = rng.choice([1 / 1200, 1 / 400])
        assert q.step(0.0, list(x), u, dt) == plain.step(0.0, list(x), u, dt)


def test_a_whole_step_one_bit_off_is_refused(monkeypatch, tmp_path, capsys):
    pytest.importorskip("numba")
    from plants.copter import jit

    monkeypatch.delenv("MAVSITL_JIT", raising=False)
    monkeypatch.setenv("MAVSITL_JIT_DIR", str(tmp_path))
    q = Quadcopter()
    assert q.use_compiled_step() and "step" in vars(q)
    good = q._step_lag.kernel_cmd

    def nudged(x, *args):
        out = good(x, *args)
        return (*out[:3], math.nextafter(out[3], 9.0), *out[4:])

    step_lag = lambda *a: None  # noqa: E731
    step_lag.kernel_cmd = nudged
    assert jit.whole_step(Quadcopter(), step_lag) is None
    assert "whole physics step differs" in capsys.readouterr().err


def _fly(v, seconds: float) -> None:
    s = v.stack
    v.run_until(lambda: s.est.position_ok, 60)
    assert s.set_role("GUIDED")[0] == 0 and s.arm()[0] == 0
    s.takeoff(10.0)
    v.run_for(seconds)


def test_compiled_step_swapped_in_mid_flight_leaves_the_flight_bit_identical(monkeypatch, tmp_path):
    """What the CLI's warm-up thread does: the same seeded flight with the compiled step
    swapped in after takeoff ends in exactly the state, estimate and outputs of the
    pure-Python flight."""
    pytest.importorskip("numba")
    from autopilot.sitl.copter import SimVehicle

    monkeypatch.delenv("MAVSITL_JIT", raising=False)
    monkeypatch.setenv("MAVSITL_JIT_DIR", str(tmp_path))
    plain, swapped = SimVehicle(seed=4), SimVehicle(seed=4)
    _fly(plain, 3.0)
    _fly(swapped, 1.0)
    assert swapped.plant._step_lag.__name__ == "step_lag"  # nothing compiled at construction
    assert swapped.plant.use_compiled_step()
    assert swapped.plant._step_lag.__name__ == "compiled_step"
    swapped.run_for(2.0)
    assert swapped.sched.time_us == plain.sched.time_us
    assert swapped.x == plain.x and swapped.x[2] < -3.0  # flying, bit for bit
    assert swapped.copter.est.pos_ned_m == plain.copter.est.pos_ned_m
    assert swapped.copter.outputs == plain.copter.outputs


def test_compiled_step_is_never_used_with_jit_0(monkeypatch, tmp_path):
    monkeypatch.setenv("MAVSITL_JIT", "0")
    monkeypatch.setenv("MAVSITL_JIT_DIR", str(tmp_path))
    q = Quadcopter()
    assert not q.use_compiled_step()
    assert q._step_lag.__name__ == "step_lag"
    assert not list(tmp_path.iterdir())  # not even the kernel's source was written


# -- every vehicle's use_compiled_physics: the quadcopter's whole step and estimator kernels,
# the airship, DORA and 747 kernels (plants/<plant>/kernel.py, plants/common/kernels.py) --
VEHICLES = ("quadcopter", "airship", "dora", "b747", "b747-consistent")


@pytest.mark.parametrize("plant", VEHICLES)
def test_compiled_plant_step_swapped_in_mid_flight_leaves_the_flight_bit_identical(plant, monkeypatch):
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
def test_compiled_plant_step_is_never_used_with_jit_0(plant, monkeypatch):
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
