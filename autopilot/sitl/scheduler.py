"""The scheduler owns simulated time: an integer tick count at one base rate, reported as
integer microseconds (floor(tick * 1e6 / rate), exact and drift-free even when the period is
not a whole number of microseconds, as at 1200 Hz). Tasks run at rates that divide the base
rate, in the order they were added, at every tick where they are due."""
from __future__ import annotations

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
        self.tick = 0
        self.time_us = 0

    def add(self, name: str, rate_hz: int, fn: Callable[[int], None]) -> Task:
        """Add a task; rate_hz must divide the base rate."""
        if rate_hz <= 0 or self.base_rate_hz % rate_hz:
            raise SchedulerError(f"task {name}: rate {rate_hz} Hz does not divide the base rate "
                                 f"{self.base_rate_hz} Hz")
        t = Task(name, rate_hz, self.base_rate_hz // rate_hz, fn)
        self.tasks.append(t)
        return t

    def step(self) -> None:
        """Run every task due at the current time, then advance time by one base period."""
        k, now = self.tick, self.time_us
        for t in self.tasks:
            if k % t.divider == 0:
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
