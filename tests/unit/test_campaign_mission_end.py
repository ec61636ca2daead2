"""The ends of a campaign's mission flight (autopilot/campaign/mission_end.py): the time limit
derived from the mission's length at WPNAV_SPEED, the progress watch, and the spec's keys."""

from __future__ import annotations

import os

import pytest

from autopilot.campaign import mission_end as me
from autopilot.campaign.flights import read_mission
from autopilot.campaign.spec import SpecError, parse_spec

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BOX = read_mission(os.path.join(ROOT, "missions", "quad_box_30m.waypoints"))

SPEC = """\
[campaign]
name = "box"
time_limit_s = 300
no_progress_s = 20
[axes]
plant = ["quadcopter"]
scenario = ["missions/quad_box_30m.waypoints"]
seed = [1]
"""


def test_the_box_targets_are_its_corners_the_takeoff_height_and_home():
    t = me.item_targets(BOX)
    assert t[1] == (None, None, 10.0)  # takeoff: height only
    assert t[2][0] == pytest.approx(30.0, abs=0.1) and t[2][1] == pytest.approx(0.0, abs=1e-6)
    assert t[3][0] == pytest.approx(30.0, abs=0.1) and t[3][1] == pytest.approx(30.0, abs=0.1)
    assert t[6] == (0.0, 0.0, 0.0)  # RTL: home, on the ground


def test_the_time_limit_is_the_path_at_wpnav_speed_times_the_factor_plus_the_margin():
    # 10 m up, four 30 m sides, 10 m down: 140 m
    assert me.time_limit_s(BOX, 5.0) == pytest.approx(140.0 / 5.0 * me.TIME_FACTOR + me.TIME_MARGIN_S, abs=0.5)
    assert me.time_limit_s(BOX, 2.5) > me.time_limit_s(BOX, 5.0)
    assert me.time_limit_s(BOX, None) == me.MISSION_TIMEOUT_S  # no WPNAV_SPEED: the old cap


def test_the_watch_ends_a_flight_stuck_short_of_its_item_and_not_one_that_closes_in():
    w = me.ProgressWatch(BOX, no_progress_s=10.0)
    assert w.update(2, (0.0, 0.0, 10.0), 0.0) is None
    for k in range(1, 30):  # 0.5 m/s towards item 2 (north 30 m): never ends
        assert w.update(2, (0.5 * k, 0.0, 10.0), float(k)) is None
    w = me.ProgressWatch(BOX, no_progress_s=10.0)
    ends = [(t * 0.5, w.update(2, (14.5, 0.3 * (t % 2), 10.0), t * 0.5)) for t in range(0, 40)]  # jitters, stays
    t_end, why = next((t, y) for t, y in ends if y)
    assert t_end == 10.0
    assert why.startswith("no progress towards item 2 for 10 s (15.5 m from it, best 15.5 m)")
    assert w.update(3, (14.5, 0.0, 10.0), 50.0) is None  # a new item starts a new watch


def test_an_items_hold_time_is_added_to_the_allowed_time():
    held = [BOX[0], BOX[1], BOX[2].__class__(**{**BOX[2].__dict__, "param1": 30.0})]
    w = me.ProgressWatch(held, no_progress_s=10.0)
    w.update(2, (30.0, 0.0, 10.0), 0.0)
    assert w.update(2, (30.0, 0.0, 10.0), 35.0) is None
    assert "for 40 s" in w.update(2, (30.0, 0.0, 10.0), 40.0)


def test_the_spec_carries_its_limits_into_every_case_and_refuses_bad_ones():
    s = parse_spec(SPEC, "box.toml")
    assert s.limits == {"time_limit_s": 300.0, "no_progress_s": 20.0}
    case = s.cases()[0].as_dict()
    assert case["limits"] == {"time_limit_s": 300.0, "no_progress_s": 20.0}
    plain = parse_spec(SPEC.replace("time_limit_s = 300\nno_progress_s = 20\n", ""), "box.toml")
    assert "limits" not in plain.cases()[0].as_dict()  # an old case keeps its hash
    assert plain.cases()[0].key != s.cases()[0].key
    with pytest.raises(SpecError) as e:
        parse_spec(SPEC.replace("no_progress_s = 20", "no_progress_s = -1"), "box.toml")
    assert e.value.line == 4 and "no_progress_s" in e.value.reason
