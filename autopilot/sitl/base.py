"""SimVehicleBase: what every vehicle's composition root shares (simulated time, the sink
task hook, the telemetry builders, truth and estimate in home coordinates)."""
from __future__ import annotations

from autopilot.frames import geodetic_to_ne, ned_to_geodetic
from autopilot.sitl.sim_params import apply_sim_target, sim_target

class SimVehicleBase:
    """Subclasses set `sched`, `home`, `stack`, SIM_VEHICLE (their column in sim_params) and
    implement `truth_pose()`."""

    SIM_VEHICLE = ""              # the vehicle's column in sim_params.ROWS

    SINKS_BEFORE = "physics"      # added tasks run after control, before this one

    def add_task(self, name: str, rate_hz: int, fn) -> None:
        """Add a sink or service task; it runs after control, before SINKS_BEFORE."""
        self.sched.add(name, rate_hz, fn, before=self.SINKS_BEFORE)

    def messages(self, server):
        from autopilot.mavlink.messages import VehicleMessages
        return VehicleMessages(self.stack, server)

    def apply_sim_param(self, name: str, v: float) -> bool:
        """Set the model attribute a SIM_ parameter drives (sim_params.ROWS); False if none."""
        return apply_sim_target(self, sim_target(self.SIM_VEHICLE, name), v)

    @staticmethod
    def sensor_task(sensor, truth, feed):
        """A scheduler task: sample `sensor` from `truth` and feed the sample, if one is due."""
        def task(now_us: int) -> None:
            s = sensor.sample(now_us, truth)
            if s is not None:
                feed(s)
        return task

    # -- truth and estimate in home coordinates -----------------------------------------------
    def truth_geodetic(self) -> tuple[float, float, float]:
        n, e, up = self.truth_pose()[:3]
        return ned_to_geodetic(self.home[0], self.home[1], self.home[2], n, e, -up)

    def estimate_from_home(self) -> tuple[float, float, float] | None:
        """The estimated position as (north m, east m) from home and altitude MSL m."""
        e = self.stack.est
        if e.origin is None:
            return None
        lat, lon, alt = ned_to_geodetic(e.origin[0], e.origin[1], e.origin[2], *e.pos_ned_m)
        n, ea = geodetic_to_ne(self.home[0], self.home[1], lat, lon)
        return n, ea, alt

    # -- running -------------------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return self.sched.time_us * 1e-6

    def run_for(self, seconds: float, stop=None) -> None:
        self.sched.run_until(self.sched.time_us + int(round(seconds * 1e6)), stop)

    def run_until(self, cond, timeout_s: float) -> bool:
        """Step until cond() is true (checked every tick); False on timeout."""
        end = self.sched.time_us + int(timeout_s * 1e6)
        while self.sched.time_us < end:
            self.sched.step()
            if cond():
                return True
        return False
