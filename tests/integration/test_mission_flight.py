"""A whole AUTO mission in one process over the in-memory MAVLink link: every item is
reported reached, in order, and the vehicle lands and disarms."""

from __future__ import annotations

import math

import pytest
from support import Harness, m
from test_mavlink_services import box_items, upload

from autopilot.frames import geodetic_to_ne
from autopilot.vehicles.copter import modes as md


@pytest.mark.parametrize("ctrl", [0, 1], ids=["pid", "lqr"])
def test_box_mission_reaches_every_item_in_order_and_lands(ctrl):
    h = Harness(seed=41, extra_params={"CTRL_TYPE": ctrl})
    h.wait_position()
    items = box_items()
    assert upload(h, items).type == m.MAV_MISSION_ACCEPTED
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, md.GUIDED).result == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, md.AUTO).result == 0
    assert h.command(m.MAV_CMD_MISSION_START).result == 0
    h.gcs.clear()
    track = []
    assert h.until(lambda: track.append((h.v.x[0], h.v.x[1], -h.v.x[2])) or not h.c.armed, 200.0)
    h.run(1.0)
    reached = [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")]
    assert reached == list(range(1, len(items)))
    # each corner was passed within 2.5 m (the acceptance radius is 2 m)
    home = h.v.home
    for it in items[2:6]:
        n, e = geodetic_to_ne(home[0], home[1], it.x * 1e-7, it.y * 1e-7)
        closest = min(math.hypot(p[0] - n, p[1] - e) for p in track)
        assert closest < 2.5, f"item {it.seq} missed by {closest:.2f} m"
    assert max(p[2] for p in track) < 16.0  # RTL climbs to RTL_ALT = 15 m
    assert math.hypot(h.v.x[0], h.v.x[1]) < 2.0  # landed at home
    texts = h.statustexts()
    assert "Mission complete" in texts
    cur = h.gcs.of_type("MISSION_CURRENT")
    assert cur[-1].mission_state == m.MISSION_STATE_COMPLETE


@pytest.mark.parametrize("ctrl", [0, 1], ids=["pid", "lqr"])
def test_loiter_time_and_speed_change_items_are_obeyed(ctrl):
    import os

    from test_mavlink_services import MISSIONS, item

    from gcs_tools.waypoints import load_wpl

    h = Harness(seed=42, extra_params={"CTRL_TYPE": ctrl})
    h.wait_position()
    ws = load_wpl(os.path.join(MISSIONS, "quad_loiter_speed.waypoints"))
    items = [
        item(
            w.seq,
            w.command,
            w.lat,
            w.lon,
            w.alt,
            w.param1,
            w.param2,
            {0: m.MAV_FRAME_GLOBAL_INT, 3: m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}[w.frame],
        )
        for w in ws
    ]
    assert upload(h, items).type == m.MAV_MISSION_ACCEPTED
    h.c.set_mode(md.GUIDED)
    h.c.arm()
    assert h.c.mission_start()[0] == 0
    home = h.v.home
    n4, e4 = geodetic_to_ne(home[0], home[1], ws[4].lat, ws[4].lon)
    speeds, at_item4 = [], []

    def rec():
        speeds.append((h.c.mission_current, math.hypot(h.v.x[3], h.v.x[4])))
        if h.c.mission_current == 4 and math.hypot(h.v.x[0] - n4, h.v.x[1] - e4) < 2.0:
            at_item4.append(h.v.time_s)
        return not h.c.armed

    assert h.until(rec, 300.0)
    leg3 = max(s for cur, s in speeds if cur == 3)  # after DO_CHANGE_SPEED 3 m/s
    leg6 = max(s for cur, s in speeds if cur == 6)  # after DO_CHANGE_SPEED 8 m/s
    assert 2.6 < leg3 < 3.6
    assert 6.5 < leg6 < 8.8
    loiter_s = at_item4[-1] - at_item4[0]  # item 4 is NAV_LOITER_TIME 5 s
    assert 4.5 <= loiter_s < 8.0  # the hold starts when the estimate is within WPNAV_RADIUS
