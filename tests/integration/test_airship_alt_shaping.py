"""LOITER altitude targets streamed by a GCS are shaped by default (acceleration and jerk
limited, the reference trailing the stream by its stopping distance, half its velocity fed
forward to the PID; under the LQR a state reference and input feed-forward from the seed's
linear model, x_e anti-windup and a jerk within the thrust's pitch authority), so `gcs_tools
altitude-ramp --to 10 --rate 1` and the gentle 0.5 m/s climb end without the 1-3 m overshoot
of the raw stream under either law; missions and the seed scenarios keep the raw ramp."""

from __future__ import annotations

import math

import pytest
from support import Harness, m

from autopilot.vehicles.airship import modes as am
from autopilot.vehicles.airship.guidance import KinematicShaper
from gcs_tools.ramp import TYPE_MASK


def _ramp(ctrl: int, rate: float = 1.0, from_ground: bool = False, seed: int = 7, **params) -> dict:
    """What gcs_tools altitude-ramp --to 10 --rate <rate> streams (10 Hz): after a takeoff
    to 3 m, or (from_ground) from where the airship sits, as the tool starts an airship."""
    h = Harness(seed=seed, plant="airship", extra_params={"CTRL_TYPE": ctrl, **params})
    h.wait_position()
    assert h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, am.LOITER).result == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    if not from_ground:
        assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 3.0).result == 0
        assert h.until(lambda: abs(h.v.x[5] - 3.0) < 0.3 and h.c.alt_ref.arrived, 60)
        h.run(10.0)
    gpi = h.gcs.of_type("GLOBAL_POSITION_INT")[-1]
    alt0, t0 = h.c.alt_above_home_m(), h.v.time_s
    peak, ref_peak, lag, refs = -math.inf, -math.inf, 0.0, []
    end_s = (10.0 - alt0) / rate
    while h.v.time_s - t0 < end_s + 40.0:
        t = h.v.time_s - t0
        alt = min(10.0, alt0 + rate * t)
        climb = rate if alt < 10.0 else 0.0
        h.gcs.send(
            m.MAVLink_set_position_target_global_int_message(
                int(h.v.time_s * 1000),
                1,
                1,
                m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                TYPE_MASK,
                gpi.lat,
                gpi.lon,
                alt,
                0,
                0,
                -climb,
                0,
                0,
                0,
                0,
                0,
            )
        )
        for _ in range(5):
            h.run(0.02)
            refs.append(h.c.alt_ref.climb_rate)
            ref_peak = max(ref_peak, h.c.alt_ref.value)
            if 5.0 < t < end_s:
                lag = max(lag, alt - h.v.x[5])
        if alt >= 10.0:
            peak = max(peak, h.v.x[5])
    return {
        "over_m": peak - 10.0,
        "ref_over_m": ref_peak - 10.0,
        "final_m": h.v.x[5],
        "lag_m": lag,
        "climb_max": max(refs),
        "h": h,
    }


@pytest.fixture(scope="module")
def pid_runs() -> dict:
    return {"steep": _ramp(0), "gentle": _ramp(0, rate=0.5, from_ground=True, seed=4)}


@pytest.mark.parametrize("case", ["steep", "gentle"])
def test_shaped_ramps_end_less_than_half_a_metre_over_under_the_default_pid(pid_runs, case):
    """The default (ASHIP_ALT_ACC 1, ASHIP_ALT_JERK 1, ASHIP_ALT_FF 0.5): --rate 1 from 3 m
    and the gentle 0.5 m/s climb from the ground (as tests/e2e/test_airship_udp.py flies it)."""
    r = pid_runs[case]
    assert r["over_m"] < 0.5
    assert r["ref_over_m"] < 0.05  # the reference itself stops at the target
    assert r["final_m"] == pytest.approx(10.0, abs=0.3)
    assert r["climb_max"] <= 1.0 + 1e-9  # never faster than the stream


@pytest.mark.parametrize("case, lag_max", [("steep", 4.5), ("gentle", 2.0)])
def test_the_shaped_ramp_is_still_tracked(pid_runs, case, lag_max):
    """The price of stopping without overshoot: the reference trails the stream by its
    stopping distance (v^2/a at half the limits, 1 m at 1 m/s) and the airship trails the
    reference; both bounded."""
    assert pid_runs[case]["lag_m"] < lag_max


def test_the_raw_stream_overshoots_by_metres():
    """ASHIP_ALT_ACC 0 turns the shaping off: the seed PID then overshoots by more than 2 m."""
    assert _ramp(0, ASHIP_ALT_ACC=0.0)["over_m"] > 2.0


def test_the_full_velocity_feed_forward_overshoots_the_steep_ramp():
    """Why ASHIP_ALT_FF is 0.5: with the whole shaped velocity in the PID's D term the airship
    keeps climbing after the reference brakes (the elevator's first response is the wrong way)."""
    assert _ramp(0, ASHIP_ALT_FF=1.0)["over_m"] > 0.5


def test_regression_shaped_ramp_figures(pid_runs):
    """Ours: PID steep (seed 7) 0.28 m over, 3.65 m behind the stream; gentle (seed 4) 0.19 m."""
    assert pid_runs["steep"]["over_m"] == pytest.approx(0.276, abs=0.02)
    assert pid_runs["gentle"]["over_m"] == pytest.approx(0.185, abs=0.02)


@pytest.fixture(scope="module")
def lqr_runs() -> dict:
    return {"steep": _ramp(1), "gentle": _ramp(1, rate=0.5, from_ground=True, seed=4)}


@pytest.mark.parametrize("case", ["steep", "gentle"])
def test_shaped_ramps_end_less_than_half_a_metre_over_under_the_lqr(lqr_runs, case):
    """CTRL_TYPE 1 with the defaults (LQR_REF_FF 1): the same two ramps as the PID's. On the
    seed's level reference (LQR_REF_FF 0, below) the steep one ends 1.50 m over."""
    r = lqr_runs[case]
    assert r["over_m"] < 0.5
    assert r["ref_over_m"] < 0.05
    assert r["final_m"] == pytest.approx(10.0, abs=0.3)
    assert r["climb_max"] <= 1.0 + 1e-9


@pytest.mark.parametrize("case, lag_max", [("steep", 4.0), ("gentle", 2.0)])
def test_the_lqrs_shaped_ramp_is_still_tracked(lqr_runs, case, lag_max):
    """The jerk limit (about 0.16 m/s^3) costs lag: bounded, and under the PID's on the steep ramp."""
    assert lqr_runs[case]["lag_m"] < lag_max


def test_the_lqr_on_the_seeds_level_reference_overshoots_the_steep_ramp():
    """LQR_REF_FF 0: theta_ref at trim while the reference climbs; the LQR climbs by speeding
    up on full thrust and cannot brake (thrust >= 0): more than a metre over."""
    assert _ramp(1, LQR_REF_FF=0)["over_m"] > 1.0


def test_the_lqrs_jerk_limit_follows_the_law_and_is_set_in_place():
    """CTRL_TYPE 1 caps the shaper's jerk at the LQR's (ASHIP_ALT_JERK above it); CTRL_TYPE 0
    or LQR_REF_FF 0 gives ASHIP_ALT_JERK back. The shaper is changed in place, so a stream
    being shaped goes on from where it is; a thrust limit below trim keeps a usable jerk."""
    h = Harness(seed=1, plant="airship")
    c = h.c
    sh = c.alt_ref.shaper
    sh.start(4.2, 0.3)
    assert sh.jerk_max == 1.0
    c.params.set("CTRL_TYPE", 1)
    assert c.alt_ref.shaper is sh and (sh.pos, sh.vel) == (4.2, 0.3)
    assert sh.jerk_max == pytest.approx(c.lqr.shaped_jerk_max()) and 0.15 < sh.jerk_max < 0.18
    c.params.set("ASHIP_ALT_JERK", 0.05)
    assert sh.jerk_max == 0.05
    c.params.set("ASHIP_ALT_JERK", 1.0)
    c.params.set("LQR_REF_FF", 0)
    assert sh.jerk_max == 1.0 and not c.lqr.ref_ff
    c.params.set("LQR_REF_FF", 1)
    assert sh.jerk_max < 0.18 and c.lqr.ref_ff
    c.params.set("ASHIP_THR_MAX", 2.0)  # below the trim thrust (4.47 N): no margin at all
    assert c.alt_ref.shaper.jerk_max == 0.01
    c.params.set("CTRL_TYPE", 0)
    assert c.alt_ref.shaper.jerk_max == 1.0


def test_regression_lqr_shaped_ramps(lqr_runs):
    """Ours: LQR steep (seed 7) 0.27 m over, 3.28 m behind the stream; gentle (seed 4) 0.19 m;
    on the seed's level reference (LQR_REF_FF 0) the gentle climb 0.30 m, see docs/airship.md."""
    assert lqr_runs["steep"]["over_m"] == pytest.approx(0.269, abs=0.03)
    assert lqr_runs["gentle"]["over_m"] == pytest.approx(0.19, abs=0.03)
    assert _ramp(1, rate=0.5, from_ground=True, seed=4, LQR_REF_FF=0)["over_m"] == pytest.approx(0.298, abs=0.03)


def test_shaper_respects_its_limits_and_stops_on_a_still_target():
    s = KinematicShaper(accel_max=0.5, jerk_max=1.0)
    s.start(0.0, 0.0)
    dt, prev_acc, top = 0.02, 0.0, 0.0
    for _ in range(int(40 / dt)):
        pos, vel = s.step(10.0, 1.0, dt)
        assert abs(s.acc) <= 0.5 + 1e-12 and abs(s.acc - prev_acc) <= 1.0 * dt + 1e-12
        assert abs(vel) <= 1.0 + 0.5 * dt
        prev_acc, top = s.acc, max(top, pos)
    assert pos == pytest.approx(10.0, abs=1e-3) and top < 10.0 + 0.05
    # the leash keeps it near a follower that does not move
    s.leash_m = 0.5
    s.start(0.0, 0.0)
    for _ in range(200):
        pos, _ = s.step(10.0, 1.0, dt, follower_pos=0.0)
    assert abs(pos) <= 0.5 + 1e-12


@pytest.mark.parametrize("acc, jerk", [(0.3, 0.3), (1.0, 1.0), (1.0, 0.2), (0.2, 1.0)])
@pytest.mark.parametrize("rate", [0.5, 1.0])
def test_shaper_stops_a_ramp_at_its_end_without_overshoot(acc, jerk, rate):
    """A ramp that stops (as altitude-ramp's does): the reference ends on it, overshooting
    by less than 5 cm, and trails it during the ramp by about its stopping distance."""
    s = KinematicShaper(accel_max=acc, jerk_max=jerk)
    s.start(0.0, 0.0)
    dt, t, top, lag = 0.02, 0.0, 0.0, 0.0
    while t < 10.0 / rate + 60.0:
        p = min(10.0, rate * t)
        pos, vel = s.step(p, 1.0, dt)
        t += dt
        top = max(top, pos)
        if 0.5 * 10.0 / rate < t < 10.0 / rate:
            lag = max(lag, p - pos)
    assert top < 10.0 + 0.05 and pos == pytest.approx(10.0, abs=1e-3)
    assert lag < 2.0 * rate**2 / acc + 2.0 * rate
