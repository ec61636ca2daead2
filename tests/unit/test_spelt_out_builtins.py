"""The DORA and 747 control steps spell out a few builtins and library calls for speed
(min/max clips, euler_to_quat with zero angles): each must give the original expression's
result bit for bit (repr equal, so signed zeros and NaN count), on random and edge inputs."""

from __future__ import annotations

import math
import random

import pytest

from autopilot.frames import euler_to_quat
from autopilot.vehicles.b747.stack import roll_yaw_quat
from autopilot.vehicles.dora.laws import clamp3, mix_surge_first
from autopilot.vehicles.dora.stack import yaw_quat
from plants.dora.model import Dora

EDGES = [0.0, -0.0, 1e-320, -1e-320, math.pi, -math.pi, 2 * math.pi, math.pi / 2, 1e300, -1e300, math.nan]


def _randoms(n: int, lo: float, hi: float, seed: int) -> list[float]:
    rng = random.Random(seed)
    return [rng.uniform(lo, hi) for _ in range(n)] + EDGES


def test_yaw_quat_is_euler_to_quat_with_zero_roll_and_pitch():
    for psi in _randoms(20000, -10.0, 10.0, 1):
        assert repr(yaw_quat(psi)) == repr(euler_to_quat(0.0, 0.0, psi))


def test_roll_yaw_quat_is_euler_to_quat_with_zero_pitch():
    rolls, yaws = _randoms(3000, -4.0, 4.0, 2), _randoms(3000, -10.0, 10.0, 3)
    for phi, psi in [*zip(rolls, yaws), *((a, b) for a in EDGES for b in EDGES)]:
        assert repr(roll_yaw_quat(phi, psi)) == repr(euler_to_quat(phi, 0.0, psi))


def _builtin_clamp3(t1, t2, t3, lo, hi, t3_max):
    return min(hi, max(lo, t1)), min(hi, max(lo, t2)), min(t3_max, max(-t3_max, t3))


@pytest.mark.parametrize("lo, hi, t3_max", [(-10.0, 20.0, 5.0), (0.0, 0.0, 0.0), (-0.0, 1.0, 2.0)])
def test_clamp3_is_the_builtin_clips(lo, hi, t3_max):
    vals = _randoms(3000, -30.0, 30.0, 4) + [lo, hi, -t3_max, t3_max, math.inf, -math.inf]
    rng = random.Random(5)
    for t1 in vals:
        t2, t3 = rng.choice(vals), rng.choice(vals)
        assert repr(clamp3(t1, t2, t3, lo, hi, t3_max)) == repr(_builtin_clamp3(t1, t2, t3, lo, hi, t3_max))


def test_dora_plant_clamp_is_the_builtin_clips():
    plant = Dora()
    p = plant.params
    vals = _randoms(3000, -3 * p.thrust_max_n, 3 * p.thrust_max_n, 6) + [p.thrust_min_n, p.thrust_max_n]
    rng = random.Random(7)
    for t1 in vals:
        t2, t3 = rng.choice(vals), rng.choice(vals)
        want = _builtin_clamp3(t1, t2, t3, p.thrust_min_n, p.thrust_max_n, p.t3_max_n)
        assert repr(plant.clamp_inputs(t1, t2, t3)) == repr(want)


def _builtin_mix(t1, t2, lo, hi, yaw_reserve=0.3):
    """mix_surge_first as it was written with min() and a clip function."""

    def clip(v, a, b):
        return a if v < a else b if v > b else v

    if lo <= t1 <= hi and lo <= t2 <= hi:
        return t1, t2
    if not (math.isfinite(t1) and math.isfinite(t2)):
        return 0.0, 0.0
    k = 1.0 - yaw_reserve
    mean = clip(0.5 * (t1 + t2), k * lo, k * hi)
    room = min(hi - mean, mean - lo)
    half = clip(0.5 * (t1 - t2), -room, room)
    return mean + half, mean - half


def test_mix_surge_first_is_the_min_and_clip_version():
    vals = _randoms(4000, -40.0, 40.0, 8) + [10.0, -10.0, 7.0, -7.0, math.inf]
    rng = random.Random(9)
    for t1 in vals:
        t2 = rng.choice(vals)
        for lo, hi in ((-10.0, 10.0), (-4.0, 12.0), (0.0, 0.0)):
            assert repr(mix_surge_first(t1, t2, lo, hi)) == repr(_builtin_mix(t1, t2, lo, hi))
