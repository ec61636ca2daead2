"""Wall-clock pacing for --speedup: the only place that reads the wall clock."""

from __future__ import annotations

import time


class Pacer:
    """Keeps simulated time at wall time x speedup (0 = as fast as possible). Counts overruns:
    pace checks where the simulation was behind by more than `overrun_s` of wall time."""

    def __init__(self, speedup: float, overrun_s: float = 0.05) -> None:
        if speedup < 0:
            raise ValueError("speedup must be >= 0")
        self.speedup = speedup
        self.overrun_s = overrun_s
        self.overruns = 0
        self._wall0 = time.monotonic()
        self._sim0_us = 0

    wall_s = staticmethod(time.monotonic)  # the wall clock (s); read at every MAVLink poll

    def reset(self, sim_us: int) -> None:
        self._wall0 = time.monotonic()
        self._sim0_us = sim_us

    def pace(self, sim_us: int) -> None:
        """Sleep until wall time catches up with sim_us; if far behind, count it and re-anchor."""
        if self.speedup <= 0:
            return
        target = self._wall0 + (sim_us - self._sim0_us) * 1e-6 / self.speedup
        ahead = target - time.monotonic()
        if ahead > 0:
            time.sleep(ahead)
        elif -ahead > self.overrun_s:
            self.overruns += 1
            if -ahead > 0.5:  # do not try to catch up a long stall
                self.reset(sim_us)


class SimClock(Pacer):
    """A pacer whose 'wall' clock is the simulated clock of `vehicle`, for MAVLink servers run
    in simulated time (deterministic protocol timeouts: campaigns, in-memory tests)."""

    def __init__(self, vehicle) -> None:
        super().__init__(0)
        self.vehicle = vehicle

    def wall_s(self) -> float:
        return self.vehicle.sched.time_us * 1e-6
