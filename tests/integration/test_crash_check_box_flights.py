"""The crash check on real flights: the box mission (missions/quad_box_30m.waypoints) as the
reference flights fly it swings its roll through about 0.6 rad at each corner (leaning past
the check's 15 deg) and never comes near a crash-disarm, under the PID and the LQR."""

from __future__ import annotations

import math
import os

import pytest

from autopilot.campaign import flights

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BOX = os.path.join(ROOT, "missions", "quad_box_30m.waypoints")


@pytest.mark.parametrize("ctrl", [0, 1])
def test_the_box_missions_corner_rolls_never_trip_the_crash_check(monkeypatch, ctrl):
    seen = {}
    make = flights._vehicle

    def vehicle(plant, params, seed):
        v = seen["v"] = make(plant, params, seed)
        seen["roll"] = []

        def track(now_us):
            seen["roll"].append(v.truth_pose()[3])
            seen["err"] = max(seen.get("err", 0.0), v.stack.copter_failsafes.crash.angle_err_deg)

        v.add_task("roll", 50, track)
        return v

    monkeypatch.setattr(flights, "_vehicle", vehicle)
    m = flights.fly_mission("quadcopter", {"CTRL_TYPE": ctrl, "WP_PASS_THRU": 0}, 1, BOX)
    crash = seen["v"].stack.copter_failsafes.crash
    assert m["success"] == 1.0 and m["crashed"] == 0.0
    roll = seen["roll"]
    assert max(roll) - min(roll) > 0.55 and max(map(abs, roll)) > math.radians(17)  # hard corners
    assert crash.longest_s < 1.0  # never half way to the 2 s that disarm
    print(f"CTRL_TYPE {ctrl}: roll {min(roll):.2f}..{max(roll):.2f} rad, AngErr up to {seen['err']:.1f} deg")
