"""The shared mission engine (autopilot/mission.py) on a fake stack: DO items run in order before
the next NAV item, DO_JUMP repeats param2 times (-1 for ever), MISSION_CURRENT and
MISSION_ITEM_REACHED carry NAV items only, completion and its hook, unknown commands skipped."""

from __future__ import annotations

from autopilot import mission as mi


class FakeStack:
    def __init__(self, items):
        self.mission_items = items
        self.mission_current = 0
        self.log: list[tuple] = []
        self.speed = None

    def set_mission_current(self, seq):
        if seq != self.mission_current:
            self.mission_current = seq
            self.log.append(("current", seq))

    def mission_item_reached(self, seq):
        self.log.append(("reached", seq))

    def set_speed_override(self, v):
        self.speed = v
        self.log.append(("speed", v))

    def set_home_from_item(self, item):
        self.log.append(("home", item.seq))


class Commands(mi.MissionCommands):
    """Each waypoint takes `ticks` verify calls; a land item finishes the flight."""

    def __init__(self, stack, ticks=2):
        super().__init__(stack)
        self.ticks = ticks
        self.left = 0
        self.completed: list[tuple] = []

    def start_waypoint(self, item):
        self.left = self.ticks
        self.stack.log.append(("start", item.seq))

    def verify_waypoint(self, item, dt_s):
        self.left -= 1
        return mi.REACHED if self.left <= 0 else mi.RUNNING

    def verify_land(self, item, dt_s):
        return mi.FINISHED

    def complete(self, last, announce):
        self.completed.append((None if last is None else last.seq, announce))


def items(*specs):
    out = [mi.MissionItem(0, mi.NAV_WAYPOINT)]
    for cmd, p1, p2 in specs:
        out.append(mi.MissionItem(len(out), cmd, param1=p1, param2=p2))
    return out


def run(engine, n=100):
    for _ in range(n):
        engine.update(0.1)


WP, SPEED, JUMP, HOME, LAND = mi.NAV_WAYPOINT, mi.DO_CHANGE_SPEED, mi.DO_JUMP, mi.DO_SET_HOME, mi.NAV_LAND


def test_do_items_run_in_order_before_the_next_nav_item_and_are_not_reported():
    st = FakeStack(items((WP, 0, 0), (SPEED, 0, 4.0), (HOME, 0, 0), (WP, 0, 0)))
    eng = mi.MissionEngine(st, Commands(st))
    eng.start()
    run(eng)
    assert st.log == [
        ("current", 1),
        ("start", 1),
        ("reached", 1),
        ("speed", 4.0),
        ("home", 3),
        ("current", 4),
        ("start", 4),
        ("reached", 4),
    ]
    assert eng.done and eng.commands.completed == [(None, True)]


def test_do_jump_repeats_param2_times_then_goes_on():
    st = FakeStack(items((WP, 0, 0), (WP, 0, 0), (JUMP, 1, 2), (WP, 0, 0)))
    eng = mi.MissionEngine(st, Commands(st, ticks=1))
    eng.start()
    run(eng)
    reached = [s for k, s in st.log if k == "reached"]
    assert reached == [1, 2, 1, 2, 1, 2, 4]  # the first pass and two repeats
    assert eng.jump_counts == {3: 2}


def test_do_jump_minus_one_repeats_for_ever():
    st = FakeStack(items((WP, 0, 0), (JUMP, 1, -1)))
    eng = mi.MissionEngine(st, Commands(st, ticks=1))
    eng.start()
    run(eng, 50)
    assert not eng.done and [s for k, s in st.log if k == "reached"] == [1] * 50


def test_a_do_jump_loop_without_nav_items_completes_instead_of_hanging():
    st = FakeStack(items((JUMP, 2, -1), (JUMP, 1, -1)))
    eng = mi.MissionEngine(st, Commands(st))
    eng.start()
    assert eng.done and eng.commands.completed == [(None, True)]


def test_a_finished_item_is_reported_and_ends_the_mission_there():
    st = FakeStack(items((WP, 0, 0), (LAND, 0, 0), (WP, 0, 0)))
    eng = mi.MissionEngine(st, Commands(st, ticks=1))
    eng.start()
    run(eng)
    assert [s for k, s in st.log if k == "reached"] == [1, 2]
    assert eng.commands.completed == [(2, True)] and eng.current_item() is None


def test_a_nav_command_without_a_handler_counts_as_reached_and_restart_after_completion_is_at_1():
    st = FakeStack(items((mi.NAV_LOITER_UNLIM, 0, 0), (WP, 0, 0)))
    eng = mi.MissionEngine(st, Commands(st, ticks=1))
    eng.start()
    run(eng, 5)
    assert [s for k, s in st.log if k == "reached"] == [1, 2] and eng.done
    eng.start()  # as ArduPilot's resume after completion
    assert st.mission_current == 1 and not eng.done


def test_the_default_change_speed_ignores_a_non_positive_speed():
    st = FakeStack(items((SPEED, 0, -1.0), (SPEED, 0, 3.0), (WP, 0, 0)))
    eng = mi.MissionEngine(st, Commands(st))
    eng.start()
    assert st.speed == 3.0 and [e for e in st.log if e[0] == "speed"] == [("speed", 3.0)]
