"""DoraVehicle: wires the seed 001 DORA plant, the seed's sensors, wind and battery to the
DoraStack on one 100 Hz Scheduler. Tick order at each time t (all tasks that are due):
sensors sample truth at t (GPS 1 Hz, compass 100 Hz, altimeter 10 Hz) -> control (estimator,
modes, LQR or PID, altitude) -> sinks -> wind/battery (10 Hz) -> physics integrates t -> t + 0.01 s
(RK4) with the thrusts just commanded.

GPS_RAW_INT carries the seed's quantised fix: the 12-bit north/east (0.5 m steps about home)
converted to latitude/longitude; the Garmin model gives no velocity (0 in the message), its
altitude field is home plus the altimeter's height (the seed's GPS model has no altitude),
eph is the 5.69 m per-axis sigma, 6 satellites as in the seed's validation run (§5 L282)."""

from __future__ import annotations

import math

from autopilot.frames import ned_to_geodetic, wrap_pi
from autopilot.hal import GpsSample
from autopilot.mavlink.services.telemetry import STREAM_PARAMS
from autopilot.sitl.base import SimVehicleBase
from autopilot.sitl.can_attach import attach_can_mirror, can_params
from autopilot.sitl.sim_params import sim_specs
from autopilot.vehicles.dora.design import linear_model
from autopilot.vehicles.dora.params import DORA_PARAMS
from autopilot.vehicles.dora.stack import DoraStack
from plants.common.battery import Battery
from plants.common.environment import one_minus_cos
from plants.dora.model import HOVER_POINT, Dora, SeedWind
from plants.dora.sensors import DoraAltimeter, DoraCompass, DoraGps

BASE_HZ = 100
CONTROL_HZ = 100
COMPASS_HZ = 100
GPS_HZ = 1
ALT_HZ = 10
SLOW_HZ = 10
SEED_NUM_SATS = 6
SEED_WIND = SeedWind()  # SIM_SEED_WIND: the seed's timeline, from the moment it is set

SIM_PARAMS = [*sim_specs("dora")]


class DoraVehicle(SimVehicleBase):
    """The DORA airship SITL in one process (MAV_TYPE_AIRSHIP, Blimp modes)."""

    SIM_VEHICLE = "dora"

    MAV_TYPE = 7  # MAV_TYPE_AIRSHIP
    SINKS_BEFORE = "slow"  # added tasks run after control, before the battery and wind task

    def param_specs(self) -> list:
        return [*DORA_PARAMS, *STREAM_PARAMS, *SIM_PARAMS, *can_params(CONTROL_HZ)]

    def build(self) -> None:
        p = self.params
        r_gps, r_cmp, r_alt = self.rngs(self.seed, 3)
        self.plant = Dora()
        pp = self.plant.params
        self.x = self.plant.initial_state(0.0, math.radians(self.home[3]))
        self.u = [0.0, 0.0, 0.0, 0.0, 0.0]
        self.gps = DoraGps(r_gps, scale=p["SIM_GPS_SCALE"])
        self.compass = DoraCompass(r_cmp, sigma_rad=p["SIM_MAG_RND"])
        self.altimeter = DoraAltimeter(r_alt)
        self.battery = Battery(full_v=p["SIM_BATT_VOLTAGE"], capacity_mah=p["BATT_CAPACITY"])
        self._gust_t0: float | None = None
        self._seed_t0: float | None = None
        self._h_meas = 0.0
        p.subscribe("SIM_", self._on_sim_param)
        self.stack = self.dora = DoraStack(
            p, CONTROL_HZ, self._model_for, (pp.thrust_min_n, pp.thrust_max_n), pp.t3_max_n, pp.d12_m / 2.0
        )
        self.schedule(
            BASE_HZ,
            CONTROL_HZ,
            [
                ("gps", GPS_HZ, self._gps),
                ("compass", COMPASS_HZ, self._compass),
                ("altimeter", ALT_HZ, self._altimeter),
            ],
        )

    def _model_for(self, airspeed_mps: float):
        """The planar model linearised hovering nose into a wind of airspeed_mps (design.py)."""
        return linear_model(self.plant.headwind_model(airspeed_mps), HOVER_POINT)

    BANNER = (
        "Blimp V4.5.0 (mavsitl emulator)",
        "Frame: DORA airship, 2 forward + 1 vertical thruster",
        "Seed 001 DORA, sim seed {v.seed}",
    )

    def attach_can(self, bus):
        """Mirror the three thrusters on a python-can bus as DroneCAN (a sink). They are
        reversible, so they go out as ArrayCommand actuators 1-3 (T1, T2, T3 as -1..1 of their
        limits, the values SERVO_OUTPUT_RAW reports as 1500 +- 500 us), not as RawCommand,
        whose ArduPilot scaling has no reverse."""
        return attach_can_mirror(self, bus, CONTROL_HZ, servos=lambda: self.dora.outputs)

    # -- parameters ------------------------------------------------------------------------
    def _on_sim_param(self, name: str, v: float) -> None:
        if self.apply_sim_param(name, v):
            return
        if name == "SIM_GUST_SPD":
            self._gust_t0 = self.time_s if v > 0 else None
        elif name == "SIM_SEED_WIND":
            self._seed_t0 = self.time_s if v else None

    def wind_ned(self, t_s: float) -> tuple[float, float]:
        """Steady wind + the 1-cosine gust + (if on) the seed's wind timeline, as (north, east)."""
        p = self.params
        d = math.radians(p["SIM_WIND_DIR"])
        wn, we = -p["SIM_WIND_SPD"] * math.cos(d), -p["SIM_WIND_SPD"] * math.sin(d)
        if self._gust_t0 is not None:
            x = t_s - self._gust_t0
            ln = p["SIM_GUST_LEN"]
            k = one_minus_cos(x, ln) if x < 2 * ln else 1.0 - one_minus_cos(x - 2 * ln, ln)
            g = math.radians(p["SIM_GUST_DIR"])
            wn -= p["SIM_GUST_SPD"] * k * math.cos(g)
            we -= p["SIM_GUST_SPD"] * k * math.sin(g)
        if self._seed_t0 is not None:
            sn, se = SEED_WIND(t_s - self._seed_t0)
            wn += sn
            we += se
        return wn, we

    # -- tasks -----------------------------------------------------------------------------
    def _gps(self, now_us: int) -> None:
        n, e = self.gps.sample(self.x[0], self.x[1])
        h0 = self.home
        if not self.gps.enabled:
            s = GpsSample(now_us, 0, 0, 0, (0.0, 0.0, 0.0), 1, 0, 99.99, 99.99)
        else:
            lat, lon, _alt = ned_to_geodetic(h0[0], h0[1], h0[2], n, e, 0.0)
            s = GpsSample(
                now_us,
                int(round(lat * 1e7)),
                int(round(lon * 1e7)),
                int(round((h0[2] + self._h_meas) * 1000)),
                (0.0, 0.0, 0.0),
                3,
                SEED_NUM_SATS,
                self.gps.sigma_m,
                99.99,
            )
        self.dora.feed_gps(s)

    def _compass(self, now_us: int) -> None:
        self.dora.feed_compass(self.compass.sample(self.x[2]))

    def _altimeter(self, now_us: int) -> None:
        self._h_meas = self.altimeter.sample(self.x[6])
        self.dora.feed_altimeter(self._h_meas, 1.0 / ALT_HZ)

    def _control(self, now_us: int) -> None:
        self.dora.update(now_us)
        t1, t2, t3 = self.dora.thrust
        self.u[0:3] = list(self.plant.clamp_inputs(t1, t2, t3))

    def _slow(self, now_us: int) -> None:
        dt = 1.0 / SLOW_HZ
        self.u[3:5] = list(self.wind_ned(now_us * 1e-6))
        self.step_battery(now_us, [abs(o) for o in self.dora.outputs], dt)

    def _physics(self, now_us: int) -> None:
        self.x = self.plant.step(now_us * 1e-6, self.x, self.u, 1.0 / BASE_HZ)

    def use_compiled_physics(self) -> bool:
        """The numba-compiled physics step (plants/common/kernels.py) and observer step
        (autopilot/vehicles/dora/observer_kernel.py), each bit-identical to the Python one;
        True if both are in use."""
        from plants.common import compiled

        kern = compiled.kernel("autopilot.vehicles.dora.observer_kernel")
        obs = kern is not None and kern.use_compiled(self.stack)
        return compiled.use_compiled_step(self.plant) and obs

    # -- truth -----------------------------------------------------------------------------
    def truth_pose(self) -> tuple[float, float, float, float, float, float]:
        x = self.x
        return (x[0], x[1], x[6], 0.0, 0.0, x[2])

    def estimation_error(self) -> tuple[float, float, float] | None:
        est = self.estimate_from_home() if self.dora.est.position_ok else None
        if est is None:
            return None
        n, ea, alt = est
        return (
            math.hypot(n - self.x[0], ea - self.x[1]),
            abs((self.home[2] + self.x[6]) - alt),
            abs(wrap_pi(self.dora.est.euler_rad[2] - self.x[2])),
        )
