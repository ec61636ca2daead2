"""SimVehicleBase: what every vehicle's composition root shares (simulated time, the sink
task hook, the telemetry builders, truth and estimate in home coordinates)."""

from __future__ import annotations

import math

import numpy as np

from autopilot.frames import geodetic_to_ne, ned_to_geodetic
from autopilot.hal import BatterySample
from autopilot.params import ParamSpec, ParamStore
from autopilot.sitl.scheduler import Scheduler
from autopilot.sitl.sim_params import apply_sim_target, sim_target

# The shared 3D sensor models' rates (plants/common/sensors.py) and the slow task's (wind,
# battery, logs), the same on every vehicle built on them.
BARO_HZ = 50
MAG_HZ = 50
GPS_HZ = 10
SLOW_HZ = 10


class SimVehicleBase:
    """Subclasses set `sched`, `home`, `stack`, SIM_VEHICLE (their column in sim_params) and
    implement `truth_pose()`."""

    SIM_VEHICLE = ""  # the vehicle's column in sim_params.ROWS

    SINKS_BEFORE = "physics"  # added tasks run after control, before this one

    def __init__(
        self,
        home: tuple[float, float, float, float] = (-35.363262, 149.165237, 584.0, 0.0),
        seed: int = 0,
        params_file: str | None = None,
        extra_params: dict | None = None,
    ) -> None:
        """home is (lat deg, lon deg, alt m MSL, heading deg); the parameter store is built from
        param_specs(), then the file, then the extras; then build() makes the rest."""
        self.home = home
        self.seed = seed
        self.params = self.load_params(self.param_specs(), params_file, extra_params)
        self.build()

    def param_specs(self) -> list[ParamSpec]:
        """The vehicle's parameter rows, in store order."""
        raise NotImplementedError

    def build(self) -> None:
        """Plant, sensors, stack and scheduler tasks, once the parameters are loaded."""
        raise NotImplementedError

    def add_task(self, name: str, rate_hz: int, fn) -> None:
        """Add a sink or service task; it runs after control, before SINKS_BEFORE."""
        self.sched.add(name, rate_hz, fn, before=self.SINKS_BEFORE)

    BANNER: tuple[str, ...] = ()  # lines formatted with v = the vehicle

    def banner(self) -> list[str]:
        """The STATUSTEXT lines sent at start (firmware, frame, seed)."""
        return [line.format(v=self) for line in self.BANNER]

    def messages(self, server):
        from autopilot.mavlink.messages import VehicleMessages

        return VehicleMessages(self.stack, server)

    def apply_sim_param(self, name: str, v: float) -> bool:
        """Set the model attribute a SIM_ parameter drives (sim_params.ROWS); False if none."""
        return apply_sim_target(self, sim_target(self.SIM_VEHICLE, name), v)

    @staticmethod
    def load_params(specs: list[ParamSpec], params_file: str | None, extra_params: dict | None) -> ParamStore:
        """The parameter store: the specs' defaults, then the file (if any), then the extras."""
        params = ParamStore(specs)
        if params_file:
            params.load_file(params_file)
        for k, v in (extra_params or {}).items():
            params.set(k, v, save=False)
        return params

    @staticmethod
    def rngs(seed: int, n: int) -> list:
        """n independent generators from one seed (numpy SeedSequence.spawn), one per model."""
        return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]

    def build_3d_sensors(self, rngs, rates_hz: tuple[int, int, int, int]) -> None:
        """The shared IMU, barometer, GPS, magnetometer and wind (plants/common) from the SIM_
        parameters: rngs and rates in the order imu, baro, gps, mag (+ the wind's rng)."""
        from plants.common.environment import Wind
        from plants.common.sensors import Barometer, Gps, Imu, Magnetometer

        p, home = self.params, self.home
        rng_imu, rng_baro, rng_gps, rng_mag, rng_wind = rngs
        imu_hz, baro_hz, gps_hz, mag_hz = rates_hz
        self.imu = Imu(
            rng_imu, imu_hz, gyro_noise_rads=math.radians(p["SIM_GYR_RND"]), accel_noise_mps2=p["SIM_ACC_RND"]
        )
        self.baro = Barometer(rng_baro, home[2], baro_hz, noise_m=p["SIM_BARO_RND"])
        self.gps = Gps(rng_gps, home[:3], gps_hz, noise_m=p["SIM_GPS_NOISE"], vel_noise_mps=p["SIM_GPS_VNOISE"])
        self.mag = Magnetometer(rng_mag, rate_hz=mag_hz, noise_gauss=p["SIM_MAG_RND"] / 1000.0)
        self.wind = Wind(rng_wind, p["SIM_WIND_SPD"], p["SIM_WIND_DIR"], p["SIM_WIND_TURB"])

    def imu_task(self, now_us: int) -> None:
        """Refresh truth (the subclass's `_refresh_truth`), sample the IMU, feed the stack."""
        self._refresh_truth()
        s = self.imu.sample(now_us, self.truth)
        if s is not None:
            self.stack.feed_imu(s)

    def step_battery(self, now_us: int, thrust_fractions, dt_s: float) -> None:
        """Step the battery model at this load and give the stack its sample."""
        cur = self.battery.current_a(thrust_fractions)
        volts = self.battery.step(cur, dt_s)
        self.stack.feed_battery(BatterySample(now_us, volts, cur), dt_s)

    def schedule(self, base_hz: int, control_hz: int, sensor_tasks, slow_hz: int = SLOW_HZ) -> None:
        """self.sched: a Scheduler at base_hz with, in tick order (which the reference tlogs depend
        on), the (name, rate_hz, fn) sensor tasks, then `_control`, `_slow` and `_physics` (at the
        base rate)."""
        self.sched = Scheduler(base_hz)
        tasks = [*sensor_tasks, ("control", control_hz, self._control), ("slow", slow_hz, self._slow)]
        for name, rate_hz, fn in [*tasks, ("physics", base_hz, self._physics)]:
            self.sched.add(name, rate_hz, fn)

    def sensor_tasks_3d(self, rates_hz: tuple[int, int, int, int]) -> list[tuple]:
        """Scheduler tasks imu, baro, mag, gps (in that order) feeding self.stack."""
        imu_hz, baro_hz, gps_hz, mag_hz = rates_hz
        st = self.stack
        return [
            ("imu", imu_hz, self.imu_task),
            ("baro", baro_hz, self.sensor_task(self.baro, self.truth, st.feed_baro)),
            ("mag", mag_hz, self.sensor_task(self.mag, self.truth, st.feed_mag)),
            ("gps", gps_hz, self.sensor_task(self.gps, self.truth, st.feed_gps)),
        ]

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
    def prepare(self) -> None:
        """Deferred work the run needs at once, done just before its first tick (nothing by default)."""

    def warm_up(self) -> None:
        """Work a vehicle may do in a background thread after its first HEARTBEAT (imports
        and designs deferred from start-up). Nothing by default."""

    def use_compiled_physics(self) -> bool:
        """Swap in a compiled physics step that gives the same bits, if the vehicle has one
        (safe from another thread while it runs); True if in use. The CLI calls it after
        warm_up() when the run goes fast enough for the compile to pay off. None by default."""
        return False

    @property
    def time_s(self) -> float:
        return self.sched.time_us * 1e-6

    def run_for(self, seconds: float, stop=None) -> None:
        self.sched.run_until(self.sched.time_us + int(round(seconds * 1e6)), stop)

    def run_until(self, cond, timeout_s: float) -> bool:
        """Step until cond() is true (checked every tick); False on timeout."""
        return self.sched.run_until(self.sched.time_us + int(timeout_s * 1e6), cond)
