"""The airship's kept track trigonometry gives the bits of the functions it stands for."""

from __future__ import annotations

import math
import random

from autopilot.estimation import Estimate
from autopilot.frames import euler_to_quat
from autopilot.vehicles.airship.estimation import TrackTrig, longitudinal, longitudinal_cs, track_quat

SPECIAL = [0.0, -0.0, math.pi, -math.pi, 1e-300, -1e-300, math.nan]


def test_track_quat_is_euler_to_quat_with_zero_roll_bit_for_bit_signed_zeros_and_nan_included():
    rng = random.Random(1)
    for _ in range(20000):
        p = rng.choice(SPECIAL) if rng.random() < 0.1 else rng.uniform(-4.0, 4.0)
        y = rng.choice(SPECIAL) if rng.random() < 0.1 else rng.uniform(-4.0, 4.0)
        assert repr(track_quat(p, math.cos(y / 2), math.sin(y / 2))) == repr(euler_to_quat(0.0, p, y))


def test_track_trig_is_kept_for_the_same_heading_object_and_redone_for_another():
    h = math.radians(37.0)
    tr = TrackTrig(h)
    assert tr.of(h) is tr
    assert (tr.c, tr.s, tr.cy, tr.sy) == (math.cos(h), math.sin(h), math.cos(h / 2), math.sin(h / 2))
    neg = TrackTrig(0.0).of(-0.0)  # equal to 0.0, but its sine is -0.0
    assert math.copysign(1.0, neg.s) == -1.0
    other = tr.of(0.5)
    assert other is not tr and other.c == math.cos(0.5)


def _longitudinal_as_written(e, heading_rad, home_down_m):
    """The seed's states as the first version computed them (the oracle)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    xt = e.pos_ned_m[0] * c + e.pos_ned_m[1] * s
    vt = e.vel_ned_mps[0] * c + e.vel_ned_mps[1] * s
    vup = -e.vel_ned_mps[2]
    th = e.euler_rad[1]
    ct_, st = math.cos(th), math.sin(th)
    return (vt * ct_ + vup * st, vt * st - vup * ct_, th, e.rates_frd_rads[1], xt, home_down_m - e.pos_ned_m[2])


def test_longitudinal_from_kept_cos_sin_is_the_first_version_bit_for_bit():
    rng = random.Random(2)
    for _ in range(2000):
        h = rng.uniform(-math.pi, math.pi)
        v3 = lambda: tuple(rng.uniform(-20.0, 20.0) for _ in range(3))  # noqa: E731
        e = Estimate(
            0, (1.0, 0.0, 0.0, 0.0), (0.0, rng.uniform(-0.5, 0.5), h), v3(), v3(), v3(), v3(), None, True, True
        )
        d = rng.uniform(-5.0, 5.0)
        want = _longitudinal_as_written(e, h, d)
        tr = TrackTrig(h)
        for got in (longitudinal_cs(e, tr.c, tr.s, d), longitudinal(e, h, d)):
            assert (got.u_mps, got.w_mps, got.theta_rad, got.q_rads, got.xe_m, got.h_m) == want
