"""SimVehicleBase: what every vehicle's composition root shares (simulated time, the sink
task hook, the telemetry builders, truth and estimate in home coordinates)."""
from __future__ import annotations

import math

from autopilot.frames import geodetic_to_ne, ned_to_geodetic

# SIM_ parameters of the shared sensor and wind models (plants/sensors.py, plants/environment.py):
# name -> (vehicle attribute, model attribute, parameter value to model value)
SHARED_SIM_PARAMS = {
    "SIM_GYR_RND": ("imu", "gyro_noise_rads", math.radians),
    "SIM_ACC_RND": ("imu", "accel_noise_mps2", float),
    "SIM_BARO_RND": ("baro", "noise_m", float),
    "SIM_GPS_NOISE": ("gps", "noise_m", float),
    "SIM_GPS_VNOISE": ("gps", "vel_noise_mps", float),
    "SIM_GPS_DISABLE": ("gps", "enabled", lambda v: v == 0),
    "SIM_MAG_RND": ("mag", "noise_gauss", lambda v: v / 1000.0),
    "SIM_WIND_SPD": ("wind", "speed_mps", float),
    "SIM_WIND_DIR": ("wind", "from_deg", float),
    "SIM_WIND_TURB": ("wind", "turbulence_mps", float),
}


class SimVehicleBase:
    """Subclasses set `sched`, `home`, `stack` and implement `truth_pose()`."""

    SINKS_BEFORE = "physics"      # added tasks run after control, before this one

    def add_task(self, name: str, rate_hz: int, fn) -> None:
        """Add a sink or service task; it runs after control, before SINKS_BEFORE."""
        self.sched.add(name, rate_hz, fn, before=self.SINKS_BEFORE)

    def messages(self, server):
        from autopilot.mavlink.messages import VehicleMessages
        return VehicleMessages(self.stack, server)

    def apply_sim_param(self, name: str, v: float) -> bool:
        """Set a SHARED_SIM_PARAMS parameter on this vehicle's model; False if not one."""
        entry = SHARED_SIM_PARAMS.get(name)
        if entry is None:
            return False
        owner, attr, convert = entry
        setattr(getattr(self, owner), attr, convert(v))
        return True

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
    def warm_up(self) -> None:
        """Work a vehicle may do in a background thread after its first HEARTBEAT (imports
        and designs deferred from start-up). Nothing by default."""

    @property
    def time_s(self) -> float:
        return self.sched.time_us * 1e-6

    def run_for(self, seconds: float, stop=None) -> None:
        self.sched.run_until(self.sched.time_us + int(round(seconds * 1e6)), stop)

    def run_until(self, cond, timeout_s: float) -> bool:
        """Step until cond() is true (checked every tick); False on timeout."""
        return self.sched.run_until(self.sched.time_us + int(timeout_s * 1e6), cond)
