"""The scheduler owns simulated time: an integer tick count at one base rate, reported as
integer microseconds (floor(tick * 1e6 / rate), exact and drift-free even when the period is
not a whole number of microseconds, as at 1200 Hz). Tasks run at rates that divide the base
rate, in the order they were added, at every tick where they are due."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass


class SchedulerError(ValueError):
    pass


@dataclass
class Task:
    name: str
    rate_hz: int
    divider: int
    fn: Callable[[int], None]
    runs: int = 0


class Scheduler:
    def __init__(self, base_rate_hz: int) -> None:
        if base_rate_hz <= 0 or base_rate_hz > 1_000_000:
            raise SchedulerError(f"base rate {base_rate_hz} Hz must be in 1..1e6")
        self.base_rate_hz = base_rate_hz
        self.tasks: list[Task] = []
        self._table: list[list[Task]] | None = None
        self.tick = 0
        self.time_us = 0

    def add(self, name: str, rate_hz: int, fn: Callable[[int], None], before: str | None = None) -> Task:
        """Add a task (at the end, or just before the task named `before`); rate_hz must
        divide the base rate."""
        if rate_hz <= 0 or self.base_rate_hz % rate_hz:
            raise SchedulerError(f"task {name}: rate {rate_hz} Hz does not divide the base rate "
                                 f"{self.base_rate_hz} Hz")
        t = Task(name, rate_hz, self.base_rate_hz // rate_hz, fn)
        if before is None:
            self.tasks.append(t)
        else:
            names = [x.name for x in self.tasks]
            if before not in names:
                raise SchedulerError(f"no task named {before!r} to insert {name!r} before")
            self.tasks.insert(names.index(before), t)
        self._table = None
        return t

    def _build_table(self) -> list[list[Task]]:
        """Which tasks are due at each tick of one hyper-period (LCM of the dividers)."""
        period = 1
        for t in self.tasks:
            period = period * t.divider // math.gcd(period, t.divider)
        return [[t for t in self.tasks if k % t.divider == 0] for k in range(period)]

    def step(self) -> None:
        """Run every task due at the current time, then advance time by one base period."""
        k, now = self.tick, self.time_us
        table = self._table
        if table is None:
            table = self._table = self._build_table()
        for t in table[k % len(table)]:
            t.fn(now)
            t.runs += 1
        self.tick = k + 1
        self.time_us = (k + 1) * 1_000_000 // self.base_rate_hz

    def run_until(self, time_us: int, stop: Callable[[], bool] | None = None) -> None:
        """Step while time is before time_us, or until stop() returns True."""
        while self.time_us < time_us:
            self.step()
            if stop is not None and stop():
                return
