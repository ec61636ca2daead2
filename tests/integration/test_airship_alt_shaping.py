"""LOITER altitude targets streamed by a GCS are shaped (acceleration and jerk limited, kept
within a leash of the airship), so `gcs_tools altitude-ramp --to 10 --rate 1` ends without
the 2-3 m overshoot of the raw stream; missions and the seed scenarios keep the raw ramp."""

from __future__ import annotations

import math

import pytest
from support import Harness, m

from autopilot.vehicles.airship import modes as am
from autopilot.vehicles.airship.guidance import KinematicShaper
from gcs_tools.ramp import TYPE_MASK


def _ramp(ctrl: int, **params) -> dict:
    """Takeoff to 3 m, then what gcs_tools altitude-ramp --to 10 --rate 1 streams (10 Hz)."""
    # shaping is opt-in (ASHIP_ALT_ACC 0 by default): it overshoots the gentle climb from the
    # ground by 1.9 m over UDP (tests/e2e/test_airship_udp.py), so these tests ask for 0.1
    h = Harness(seed=7, plant="airship", extra_params={"CTRL_TYPE": ctrl, "ASHIP_ALT_ACC": 0.1, **params})
    h.wait_position()
    assert h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, am.LOITER).result == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 3.0).result == 0
    assert h.until(lambda: abs(h.v.x[5] - 3.0) < 0.3 and h.c.alt_ref.arrived, 60)
    h.run(10.0)
    gpi = h.gcs.of_type("GLOBAL_POSITION_INT")[-1]
    alt0, t0 = h.c.alt_above_home_m(), h.v.time_s
    peak, refs = -math.inf, []
    end_s = (10.0 - alt0) / 1.0
    while h.v.time_s - t0 < end_s + 40.0:
        t = h.v.time_s - t0
        alt = min(10.0, alt0 + t)
        climb = 1.0 if alt < 10.0 else 0.0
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
        if alt >= 10.0:
            peak = max(peak, h.v.x[5])
    return {"over_m": peak - 10.0, "final_m": h.v.x[5], "climb_max": max(refs), "h": h}


@pytest.mark.parametrize("ctrl", [0, 1], ids=["pid", "lqr"])
def test_altitude_ramp_to_10_at_1_mps_overshoots_less_than_half_a_metre(ctrl):
    r = _ramp(ctrl)
    assert r["over_m"] < 0.5
    assert r["final_m"] == pytest.approx(10.0, abs=0.3)
    assert r["climb_max"] <= 1.0 + 1e-9  # never faster than the stream


def test_the_raw_stream_overshoots_by_metres():
    """ASHIP_ALT_ACC 0 turns the shaping off: the seed PID then overshoots by more than 2 m."""
    assert _ramp(0, ASHIP_ALT_ACC=0.0)["over_m"] > 2.0


def test_regression_shaped_ramp_overshoot():
    """Ours (seed 7): PID 0.48 m, with the reference up to about 5 m behind the stream."""
    assert _ramp(0)["over_m"] == pytest.approx(0.479, abs=0.02)


def test_shaper_respects_its_limits_and_stops_on_a_still_target():
    s = KinematicShaper(accel_max=0.5, jerk_max=1.0)
    s.start(0.0, 0.0)
    dt, prev_acc, top = 0.02, 0.0, 0.0
    for _ in range(int(40 / dt)):
        pos, vel = s.step(10.0, 0.0, 1.0, dt)
        assert abs(s.acc) <= 0.5 + 1e-12 and abs(s.acc - prev_acc) <= 1.0 * dt + 1e-12
        assert abs(vel) <= 1.0 + 0.5 * dt
        prev_acc, top = s.acc, max(top, pos)
    assert pos == pytest.approx(10.0, abs=1e-3) and top < 10.0 + 0.05
    # the leash keeps it near a follower that does not move
    s.leash_m = 0.5
    s.start(0.0, 0.0)
    for _ in range(200):
        pos, _ = s.step(10.0, 1.0, 1.0, dt, follower_pos=0.0)
    assert abs(pos) <= 0.5 + 1e-12
