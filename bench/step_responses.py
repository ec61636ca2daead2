#!/usr/bin/env python3
"""Prints the tuning step responses quoted in docs/quadcopter.md and the PID<->LQR switching
bumps quoted in docs/lqr.md: full stack (sensors, estimator, controllers, plant), seed 3 (7 for
the switches), hovering at 10 m, responses measured on truth."""

from __future__ import annotations

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from autopilot.analysis.compare import hovering_copter  # noqa: E402
from autopilot.analysis.metrics import step_metrics  # noqa: E402
from autopilot.frames import quat_to_euler  # noqa: E402
from autopilot.vehicles.copter import modes as md  # noqa: E402


def hover(seed: int = 3, ctrl: int = 0):
    return hovering_copter(ctrl, seed, settle_s=5.0)


def record(v, fn, seconds):
    t0, t, y = v.time_s, [], []
    v.run_until(lambda: (t.append(v.time_s - t0), y.append(fn()))[0] is None and False, seconds)
    return t, y


def show(name, t, y, y0, yf):
    s = step_metrics(t, y, y0, yf)
    print(f"{name:28} rise {s.rise_s:5.2f} s  overshoot {s.overshoot_pct:5.1f} %  settling {s.settling_s:5.2f} s")


def main() -> None:
    v, c = hover()
    c.set_rc([1500, 1500, 1500, 1500], v.sched.time_us)
    c.set_mode(md.ALT_HOLD)
    v.run_for(2)
    target = (1595 - 1500) / 500 * math.radians(30)
    c.set_rc([1595, 1500, 1500, 1500], v.sched.time_us)
    t, y = record(v, lambda: quat_to_euler(v.x[6:10])[0], 1.5)
    show("roll 0.0995 rad (ALT_HOLD)", t, y, y[0], target)
    for ctrl, law in ((0, "PID"), (1, "LQR")):
        for dist in (5.0, 20.0):
            v, c = hover(ctrl=ctrl)
            p, n0 = c.est.pos_ned_m, v.x[0]
            c.guided_position(p[0] + dist, p[1], p[2])
            t, y = record(v, lambda: v.x[0], 12)
            show(f"{law} GUIDED position {dist:g} m", t, y, n0, n0 + dist)
    v, c = hover()
    p, a0 = c.est.pos_ned_m, -v.x[2]
    c.guided_position(p[0], p[1], p[2] - 5)
    t, y = record(v, lambda: -v.x[2], 10)
    show("altitude +5 m", t, y, a0, a0 + 5)
    v, c = hover()
    y0 = quat_to_euler(v.x[6:10])[2]
    c.yaw_t = y0 + math.radians(30)
    t, y = record(v, lambda: quat_to_euler(v.x[6:10])[2], 8)
    show("yaw 30 deg", t, y, y0, y0 + math.radians(30))
    # switching bumps: largest tick-to-tick motor change in the 0.2 s after each switch
    v, c = hover(seed=7)
    for to in (1, 0, 1, 0):
        steps, prev = [], list(c.outputs)

        def rec():
            nonlocal prev
            steps.append(max(abs(a - b) for a, b in zip(c.outputs, prev)))
            prev = list(c.outputs)
            return False

        v.run_until(rec, 1.0)
        before = max(steps[1:])
        c.params.set("CTRL_TYPE", to)
        steps.clear()
        v.run_until(rec, 0.2)
        print(f"switch to {'LQR' if to else 'PID'}: largest step {max(steps):.3f} (before: {before:.3f})")


if __name__ == "__main__":
    main()
