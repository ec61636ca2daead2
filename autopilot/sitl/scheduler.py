"""The scheduler owns simulated time: an integer tick count at one base rate, reported as
integer microseconds (floor(tick * 1e6 / rate), exact and drift-free even when the period is
not a whole number of microseconds, as at 1200 Hz). Tasks run at rates that divide the base
rate, in the order they were added, at every tick where they are due."""

from __future__ import annotations

import math
from collections.abc import Callable


class SchedulerError(ValueError):
    pass


class Task:
    """A scheduled function. `runs` counts its calls (derived from the tick count, so the
    scheduler's loop does no bookkeeping per call)."""

    __slots__ = ("name", "rate_hz", "divider", "fn", "_sched", "_first_tick")

    def __init__(
        self, name: str, rate_hz: int, divider: int, fn: Callable[[int], None], sched: Scheduler | None = None
    ) -> None:
        self.name, self.rate_hz, self.divider, self.fn = name, rate_hz, divider, fn
        self._sched = sched
        self._first_tick = sched.tick if sched is not None else 0

    @property
    def runs(self) -> int:
        """Ticks since it was added at which it was due: multiples of `divider`."""
        if self._sched is None:
            return 0
        d, now = self.divider, self._sched.tick
        return max(0, -(-now // d) - -(-self._first_tick // d))

    def __repr__(self) -> str:
        return f"Task({self.name!r}, {self.rate_hz} Hz)"


class Scheduler:
    def __init__(self, base_rate_hz: int) -> None:
        if base_rate_hz <= 0 or base_rate_hz > 1_000_000:
            raise SchedulerError(f"base rate {base_rate_hz} Hz must be in 1..1e6")
        self.base_rate_hz = base_rate_hz
        self.tasks: list[Task] = []
        self._table: list[tuple[Callable[[int], None], ...]] | None = None
        self.tick = 0
        self.time_us = 0

    def add(self, name: str, rate_hz: int, fn: Callable[[int], None], before: str | None = None) -> Task:
        """Add a task (at the end, or just before the task named `before`); rate_hz must
        divide the base rate."""
        if rate_hz <= 0 or self.base_rate_hz % rate_hz:
            raise SchedulerError(f"task {name}: rate {rate_hz} Hz does not divide the base rate {self.base_rate_hz} Hz")
        t = Task(name, rate_hz, self.base_rate_hz // rate_hz, fn, self)
        if before is None:
            self.tasks.append(t)
        else:
            names = [x.name for x in self.tasks]
            if before not in names:
                raise SchedulerError(f"no task named {before!r} to insert {name!r} before")
            self.tasks.insert(names.index(before), t)
        self._table = None
        return t

    def _build_table(self) -> list[tuple[Callable[[int], None], ...]]:
        """The functions due at each tick of one hyper-period (LCM of the dividers). Build
        it again (set `_table` to None) after changing a task's `fn`."""
        period = 1
        for t in self.tasks:
            period = period * t.divider // math.gcd(period, t.divider)
        self._table = [tuple(t.fn for t in self.tasks if k % t.divider == 0) for k in range(period)]
        return self._table

    def step(self) -> None:
        """Run every task due at the current time, then advance time by one base period."""
        self._run(self.tick + 1, None)

    def run_ticks(self, n: int) -> None:
        """step() n times."""
        self._run(self.tick + n, None)

    def run_until(self, time_us: int, stop: Callable[[], bool] | None = None) -> bool:
        """Step while time is before time_us, or until stop() (checked after every tick)
        returns True; returns whether stop() ended it."""
        # the first tick whose time floor(k * 1e6 / rate) is at or after time_us
        return self._run(-(-math.ceil(time_us) * self.base_rate_hz // 1_000_000), stop)

    def _run(self, end_tick: int, stop: Callable[[], bool] | None) -> bool:
        """The loop (one for all three callers: it is the simulation's hot path): step until
        the tick count reaches end_tick or stop() returns True after a tick."""
        rate = self.base_rate_hz
        while self.tick < end_tick:
            k = self.tick
            table = self._table or self._build_table()
            now = self.time_us
            for fn in table[k % len(table)]:
                fn(now)
            self.tick = k + 1
            self.time_us = (k + 1) * 1_000_000 // rate
            if stop is not None and stop():
                return True
        return False
