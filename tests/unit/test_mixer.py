"""Mixer on the seed 002 plus layout: signs, range, limit flags and the sign of the torque
actually produced under saturation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.airframe import plus_layout
from autopilot.mixer import Mixer


def _mixer() -> Mixer:
    return Mixer(plus_layout(0.21))


def _torques(m: Mixer, out):
    """Normalised roll, pitch and yaw torque and total thrust of motor outputs."""
    roll = sum(a * o for a, o in zip(m.rf, out))
    pitch = sum(a * o for a, o in zip(m.pf, out))
    yaw = sum(a * o for a, o in zip(m.yf, out))
    return roll, pitch, yaw, sum(out)


def _flags(m: Mixer):
    lim = m.limits
    return lim.roll_pitch, lim.yaw, lim.throttle_lower, lim.throttle_upper


def test_plus_layout_factors():
    m = _mixer()
    assert m.rf == (0.0, -1.0, 0.0, 1.0)
    assert m.pf == (1.0, 0.0, -1.0, 0.0)
    assert m.yf == (1.0, -1.0, 1.0, -1.0)


@pytest.mark.parametrize("thr", [0.0, 0.3, 0.44, 1.0])
def test_zero_attitude_demand_gives_every_motor_the_throttle(thr):
    m = _mixer()
    assert m.mix(thr, 0.0, 0.0, 0.0) == [thr] * 4
    assert _flags(m) == (False, False, False, False)


def test_positive_roll_raises_left_motor_4_and_lowers_right_motor_2():
    out = _mixer().mix(0.5, 0.2, 0.0, 0.0)
    assert out == pytest.approx([0.5, 0.4, 0.5, 0.6])


def test_positive_pitch_raises_front_motor_1():
    out = _mixer().mix(0.5, 0.0, 0.2, 0.0)
    assert out == pytest.approx([0.6, 0.5, 0.4, 0.5])


def test_positive_yaw_raises_motors_1_and_3():
    out = _mixer().mix(0.5, 0.0, 0.0, 0.4)
    assert out == pytest.approx([0.6, 0.4, 0.6, 0.4])


def test_attitude_demand_beyond_range_sets_roll_pitch_and_is_scaled():
    m = _mixer()
    out = m.mix(0.5, 3.0, 0.0, 0.0)
    assert m.limits.roll_pitch
    assert out == pytest.approx([0.5, 0.0, 0.5, 1.0])  # full differential, centred


def test_attitude_demand_within_range_does_not_set_roll_pitch():
    m = _mixer()
    m.mix(0.5, 0.9, 0.0, 0.0)
    assert not m.limits.roll_pitch


def test_yaw_beyond_headroom_is_cut_and_sets_yaw_limit():
    m = _mixer()
    out = m.mix(0.5, 0.5, 0.0, 2.0)  # roll span 0.5 leaves yaw 0.25
    assert m.limits.yaw and not m.limits.roll_pitch
    assert _torques(m, out)[2] == pytest.approx(4 * 0.25)
    m.mix(0.5, 0.5, 0.0, 1.0)  # exactly the headroom: not cut
    assert not m.limits.yaw


def test_throttle_moved_down_sets_throttle_upper():
    m = _mixer()
    out = m.mix(0.95, 0.4, 0.0, 0.0)
    assert _flags(m) == (False, False, False, True)
    assert out == pytest.approx([0.8, 0.6, 0.8, 1.0])


def test_throttle_moved_up_sets_throttle_lower():
    m = _mixer()
    out = m.mix(0.05, 0.0, -0.4, 0.0)
    assert _flags(m) == (False, False, True, False)
    assert out == pytest.approx([0.0, 0.2, 0.4, 0.2])


@pytest.mark.parametrize("thr, flag", [(1.7, "throttle_upper"), (-0.3, "throttle_lower")])
def test_throttle_outside_0_1_is_clamped_and_flagged(thr, flag):
    m = _mixer()
    out = m.mix(thr, 0.0, 0.0, 0.0)
    assert out == [min(max(thr, 0.0), 1.0)] * 4
    assert getattr(m.limits, flag)


def test_flags_are_cleared_on_the_next_unsaturated_mix():
    m = _mixer()
    m.mix(1.5, 5.0, 5.0, 5.0)
    assert any(_flags(m))
    m.mix(0.5, 0.0, 0.0, 0.0)
    assert _flags(m) == (False, False, False, False)


def test_outputs_stay_in_0_1_and_torque_keeps_the_commanded_sign():
    m = _mixer()
    rng = np.random.default_rng(2024)
    for thr, roll, pitch, yaw in rng.uniform([-0.5, -4, -4, -4], [1.5, 4, 4, 4], size=(3000, 4)):
        out = m.mix(float(thr), float(roll), float(pitch), float(yaw))
        assert all(0.0 <= o <= 1.0 for o in out)
        r, p, y, _ = _torques(m, out)
        assert r * roll >= 0.0 and p * pitch >= 0.0 and y * yaw >= -1e-12  # yaw may be cut to 0
        if abs(roll) > 1e-3:
            assert r != 0.0  # roll always gets some authority
        if abs(pitch) > 1e-3:
            assert p != 0.0
        if not m.limits.roll_pitch:
            assert r == pytest.approx(roll, abs=1e-12) and p == pytest.approx(pitch, abs=1e-12)


def test_saturated_roll_and_pitch_keep_their_ratio():
    m = _mixer()
    out = m.mix(0.5, 3.0, -1.5, 0.0)
    r, p, _, _ = _torques(m, out)
    assert m.limits.roll_pitch
    assert r / p == pytest.approx(3.0 / -1.5)


def test_nan_demand_still_gives_outputs_in_0_1():
    m = _mixer()
    for args in ((math.nan, 0.0, 0.0, 0.0), (0.5, math.nan, 0.0, 0.0), (0.5, 0.0, 0.0, math.nan)):
        out = m.mix(*args)
        assert all(0.0 <= o <= 1.0 for o in out), (args, out)
