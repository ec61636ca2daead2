"""AirshipVehicle: wires the seed 000 plant, its actuators, sensors, wind and gusts to the
airship flight stack on one Scheduler. Tick order at each time t (the tasks that are due):
sensors sample truth at t -> estimator -> control (modes, law) -> sinks -> actuators and
physics integrate t -> t + 1/100 s.

The plant is planar: truth is mapped to NED along the home heading for the sensors, which are
the shared 3D models (plants/common/sensors.py). Gusts are the seed's (§3.3): a rectangular air
velocity along body X and/or body Z, SIM_GUST_X / SIM_GUST_Z m/s for SIM_GUST_DUR s, started
in flight by writing SIM_GUST_START = 1 (it returns to 0 when the gust ends). Steady wind:
SIM_WIND_SPD / SIM_WIND_DIR (its along-track part acts), SIM_WIND_DN (vertical, + down),
SIM_WIND_TURB (Gauss-Markov turbulence, its own RNG)."""

from __future__ import annotations

import math

from autopilot.estimation import Estimator, EstimatorConfig
from autopilot.frames import wrap_pi
from autopilot.mavlink.services.telemetry import STREAM_PARAMS
from autopilot.sitl.airship_model import seed_trim
from autopilot.sitl.base import BARO_HZ, GPS_HZ, MAG_HZ, SLOW_HZ, SimVehicleBase
from autopilot.sitl.can_attach import attach_can_mirror, can_params
from autopilot.sitl.sim_params import sim_specs
from autopilot.stack import gcs_params, identity_params
from autopilot.vehicles.airship.estimation import TrackEstimator, TrackTrig, track_quat
from autopilot.vehicles.airship.guidance import Track
from autopilot.vehicles.airship.laws import TrimPoint
from autopilot.vehicles.airship.params import AIRSHIP_PARAMS
from autopilot.vehicles.airship.stack import AirshipStack, outputs_to_commands
from plants.airship.model import Airship, AirshipActuators
from plants.airship.seed import SEED_000
from plants.common.battery import Battery
from plants.common.sensors import Truth

PHYSICS_HZ = 100
CONTROL_HZ = 50
IMU_HZ = 100
SENSOR_HZ = (IMU_HZ, BARO_HZ, GPS_HZ, MAG_HZ)

# The shared estimator with airship tuning: an airship accelerates gently, so a lower
# navigation-filter process noise (0.2 vs 0.6 m/s^2) and a slower tilt correction (0.1 vs 0.3)
# halve the pitch error (0.34 -> 0.18 deg rms) and the LQR's thrust activity (std 3.6 -> 1.8 N)
# holding 10 m under the default sensor noise (seed 1, measured on this vehicle).
ESTIMATOR = EstimatorConfig(accel_noise_mps2=0.2, att_kp=0.1)

SIM_PARAMS = [*sim_specs("airship"), *can_params(CONTROL_HZ)]


class AirshipVehicle(SimVehicleBase):
    """A seed 000 airship SITL in one process: `run_for(seconds)` or attach a MAVLink server.
    It starts at rest on the ground at home, disarmed, pointing along the home heading."""

    SIM_VEHICLE = "airship"

    MAV_TYPE = 7  # MAV_TYPE_AIRSHIP

    def param_specs(self) -> list:
        return [*identity_params(), *gcs_params(), *AIRSHIP_PARAMS, *STREAM_PARAMS, *SIM_PARAMS]

    def build(self) -> None:
        self.heading_rad = math.radians(self.home[3])
        self._trig = TrackTrig(self.heading_rad)
        rngs = self.rngs(self.seed, 5)
        self.plant = Airship(SEED_000)
        self.actuators = AirshipActuators(SEED_000, (0.0, seed_trim().mu_deg, 0.0))
        self.x = self.plant.initial_state()
        self.u = [*self.actuators.value, 0.0, 0.0, 0.0, 0.0]
        self.truth = Truth()
        p = self.params
        self.build_3d_sensors(rngs, SENSOR_HZ)
        self.battery = Battery(full_v=p["SIM_BATT_VOLTAGE"], capacity_mah=p["BATT_CAPACITY"])
        self.gust_until_us: int | None = None
        p.subscribe("SIM_", self._on_sim_param)
        self._trims: dict[float, tuple] = {}
        est = TrackEstimator(Estimator(ESTIMATOR, imu_rate_hz=IMU_HZ), self.heading_rad)
        self.stack = self.airship = AirshipStack(
            p, est, CONTROL_HZ, Track(self.home[:2], self.heading_rad), self._model
        )
        self.schedule(PHYSICS_HZ, CONTROL_HZ, self.sensor_tasks_3d(SENSOR_HZ))

    def warm_up(self) -> None:
        """filterpy (a second or more to import) for the navigation filter, built at the first
        GPS fix (2 s after start): the CLI runs this in a thread once the first HEARTBEAT is out."""
        import filterpy.kalman  # noqa: F401

    def _model(self, speed_mps: float):
        """Trim and linearisation of this plant at a cruise speed (alpha = 1 deg, gamma = 0)."""
        key = round(speed_mps, 6)
        if key not in self._trims:
            t = seed_trim(self.plant.params, speed_mps)
            self._trims[key] = (TrimPoint(t.x, t.thrust_n, t.mu_deg, t.elevator_deg), t.sys)
        return self._trims[key]

    # -- the registry contract -------------------------------------------------------------------
    BANNER = (
        "Blimp V4.6.0 (mavsitl emulator)",
        "Frame: seed 000 airship, longitudinal",
        "Seed 000 airship, sim seed {v.seed}",
    )

    def attach_can(self, bus):
        """Mirror the actuators on a python-can bus as DroneCAN (a sink): the two motors as
        RawCommand (thrust fractions), vectoring and elevator as ArrayCommand (-1..1 of
        +-90 deg and +-25 deg)."""
        return attach_can_mirror(
            self,
            bus,
            CONTROL_HZ,
            motors=lambda: self.airship.outputs[:2],
            servos=lambda: [2.0 * v - 1.0 for v in self.airship.outputs[2:4]],
        )

    def _on_sim_param(self, name: str, v: float) -> None:
        if self.apply_sim_param(name, v):
            return
        if name == "SIM_GUST_START":
            if v == 1:
                self.gust_until_us = self.sched.time_us + int(round(self.params["SIM_GUST_DUR"] * 1e6))
            else:
                self.gust_until_us = None

    def use_compiled_physics(self) -> bool:
        """The numba-compiled physics step and IMU specific force (plants/common/kernels.py)
        and the navigation filter's predict and update (autopilot/navfilter_kernel.py), each
        bit-identical to the Python one; True if both are in use."""
        from plants.common import compiled

        kern = compiled.kernel("autopilot.navfilter_kernel")
        est = self.airship.estimator
        nav = kern is not None and est.inner.use_compiled_filter(kern)
        est.bind_feeds()  # in case the estimator swapped a feed of its own
        return compiled.use_compiled_step(self.plant) and nav

    def gust_active(self) -> bool:
        return self.gust_until_us is not None

    # -- tasks -------------------------------------------------------------------------------------
    def _refresh_truth(self) -> None:
        x, t = self.x, self.truth
        tr = self._trig = self._trig.of(self.heading_rad)  # the track's cos and sin, kept
        c, s = tr.c, tr.s
        th = x[2]
        cth, sth = math.cos(th), math.sin(th)
        vt = x[0] * cth + x[1] * sth
        vup = x[0] * sth - x[1] * cth
        t.pos_ned_m = (x[4] * c, x[4] * s, -x[5])
        t.vel_ned_mps = (vt * c, vt * s, -vup)
        t.q_ned_frd = track_quat(th, tr.cy, tr.sy)  # euler_to_quat(0.0, th, heading)
        t.rates_frd_rads = (0.0, x[3], 0.0)
        t.specific_force_frd = self.plant.specific_force_frd(x, self.u)

    def _control(self, now_us: int) -> None:
        self.cmd = outputs_to_commands(self.airship.update(now_us))

    def _slow(self, now_us: int) -> None:
        dt = 1.0 / SLOW_HZ
        wn, we, wd = self.wind.update(dt)
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        self.u[3] = wn * c + we * s
        self.u[4] = wd + self.params["SIM_WIND_DN"]
        if self.gust_until_us is not None and now_us >= self.gust_until_us:
            self.params.set("SIM_GUST_START", 0, save=False)  # the gust is over
        self.u[5:7] = (self.params["SIM_GUST_X"], self.params["SIM_GUST_Z"]) if self.gust_active() else (0.0, 0.0)
        thrust_frac = self.u[0] / SEED_000.thrust_max_n
        self.step_battery(now_us, [thrust_frac, thrust_frac], dt)

    def _physics(self, now_us: int) -> None:
        dt = 1.0 / PHYSICS_HZ
        try:
            cmd = self.cmd
        except AttributeError:  # before the first control step
            cmd = (0.0, self.actuators.value[1], 0.0)
        self.u[0:3] = self.actuators.step(cmd, dt)
        self.x = self.plant.step(now_us * 1e-6, self.x, self.u, dt)

    # -- truth for logs and tests --------------------------------------------------------------------
    def truth_pose(self) -> tuple[float, float, float, float, float, float]:
        """(north m, east m, up m) from home and (roll, pitch, yaw) rad."""
        x = self.x
        return (x[4] * math.cos(self.heading_rad), x[4] * math.sin(self.heading_rad), x[5], 0.0, x[2], self.heading_rad)

    def estimation_error(self) -> tuple[float, float, float] | None:
        """(horizontal m, vertical m, attitude rad) of the estimate against truth."""
        est = self.estimate_from_home()
        if est is None:
            return None
        n, ea, alt = est
        tn, te, tu = self.truth_pose()[:3]
        return (
            math.hypot(n - tn, ea - te),
            abs((self.home[2] + tu) - alt),
            abs(wrap_pi(self.airship.est.euler_rad[1] - self.x[2])),
        )
