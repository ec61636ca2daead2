"""Scheduler: rate validation, run counts, order within a tick, exact integer time."""

from __future__ import annotations

import pytest

from autopilot.sitl.scheduler import Scheduler, SchedulerError


@pytest.mark.parametrize("rate", [7, 500, 1300, 0, -50])
def test_rate_that_does_not_divide_base_rate_is_refused(rate):
    s = Scheduler(1200)
    with pytest.raises(SchedulerError):
        s.add("bad", rate, lambda now: None)
    assert s.tasks == []


@pytest.mark.parametrize("base", [0, -1, 1_000_001])
def test_base_rate_outside_1_to_1e6_is_refused(base):
    with pytest.raises(SchedulerError):
        Scheduler(base)


def test_tasks_run_at_their_rates_over_one_simulated_second():
    s = Scheduler(1200)
    times: dict[str, list[int]] = {n: [] for n in ("phys", "ctrl", "gps50", "slow")}
    for name, rate in (("phys", 1200), ("ctrl", 400), ("gps50", 50), ("slow", 10)):
        s.add(name, rate, lambda now, n=name: times[n].append(now))
    for _ in range(1200):
        s.step()
    assert [len(times[n]) for n in ("phys", "ctrl", "gps50", "slow")] == [1200, 400, 50, 10]
    assert [t.runs for t in s.tasks] == [1200, 400, 50, 10]
    assert times["slow"] == [k * 100_000 for k in range(10)]
    assert times["gps50"][:3] == [0, 20_000, 40_000]
    assert s.time_us == 1_000_000


def test_tasks_within_a_tick_run_in_the_order_added():
    s = Scheduler(1200)
    calls = []
    for name in ("a", "b", "c"):
        s.add(name, 400, lambda now, n=name: calls.append(n))
    s.step()
    assert calls == ["a", "b", "c"]


def test_before_inserts_just_before_the_named_task():
    s = Scheduler(1200)
    calls = []
    for name in ("sensors", "control", "log"):
        s.add(name, 1200, lambda now, n=name: calls.append(n))
    s.add("estimator", 400, lambda now: calls.append("estimator"), before="control")
    assert [t.name for t in s.tasks] == ["sensors", "estimator", "control", "log"]
    s.step()
    s.step()  # estimator (400 Hz) not due at tick 1
    assert calls == ["sensors", "estimator", "control", "log", "sensors", "control", "log"]


def test_before_an_unknown_task_is_refused():
    s = Scheduler(1200)
    s.add("a", 1200, lambda now: None)
    with pytest.raises(SchedulerError, match="no task named 'zzz'"):
        s.add("b", 1200, lambda now: None, before="zzz")
    assert [t.name for t in s.tasks] == ["a"]


def test_time_us_is_floor_of_tick_times_1e6_over_rate():
    s = Scheduler(1200)
    seen = []
    s.add("t", 1200, seen.append)
    for _ in range(3600):
        s.step()
    assert seen[:4] == [0, 833, 1666, 2500]
    assert seen == [k * 1_000_000 // 1200 for k in range(3600)]


def test_time_does_not_drift_after_1_2_million_ticks():
    s = Scheduler(1200)
    for _ in range(1_200_000):
        s.step()
    assert s.tick == 1_200_000
    assert s.time_us == 1_000_000_000


def test_task_added_later_runs_on_the_absolute_tick_grid():
    s = Scheduler(1200)
    seen = []
    for _ in range(5):
        s.step()
    s.add("late", 400, seen.append)  # divider 3: due at ticks 6, 9, ...
    for _ in range(6):
        s.step()
    assert seen == [6 * 1_000_000 // 1200, 9 * 1_000_000 // 1200]


def test_run_until_stops_at_the_time_or_when_stop_returns_true():
    s = Scheduler(1000)
    count = []
    s.add("t", 1000, count.append)
    s.run_until(50_000)
    assert s.time_us == 50_000 and len(count) == 50
    s.run_until(1_000_000, stop=lambda: len(count) >= 60)
    assert len(count) == 60 and s.time_us == 60_000
