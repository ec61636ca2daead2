"""B747Vehicle: the seed 003 lateral plant, its sensors and wind wired to the B747Stack on one
Scheduler (100 Hz base). Tick order at each time t (tasks that are due): sensors sample truth
at t (gyro, AHRS, vane 50 Hz; GPS 5 Hz) -> control (50 Hz, ArduPlane's loop rate) -> slow
(wind, 10 Hz) -> sinks -> physics integrates t -> t + 10 ms (RK4) with the new surface commands.

The vehicle starts in cruise: airborne at u0 = 85.75 m/s and 11 000 m MSL (the altitude at
which the seed's rho = 0.3639 kg/m^3 is the ISA density), on the `home` heading, at the `home`
position; the `home` altitude argument is ignored (the flight condition fixes it) and home is
that point at the cruise altitude."""

from __future__ import annotations

import math

import numpy as np

from autopilot.control.linearize import linearize
from autopilot.failsafe import PlanePolicy
from autopilot.frames import geodetic_to_ne, wrap_pi
from autopilot.mavlink.services.telemetry import STREAM_PARAMS
from autopilot.sitl.base import SimVehicleBase
from autopilot.sitl.can_attach import can_params
from autopilot.sitl.sim_params import sim_specs
from autopilot.stack import gcs_params, identity_params
from autopilot.vehicles.b747.params import CTRL_DOC, b747_specs, ctrl_type_spec, plane_fence_rally_params
from autopilot.vehicles.b747.stack import B747Stack
from plants.b747.model import B747Lateral
from plants.b747.seed import SEED_003, SEED_003_CONSISTENT
from plants.b747.sensors import Ahrs, RateGyro, SideslipVane
from plants.common.environment import Wind
from plants.common.sensors import Gps, Truth

PHYSICS_HZ = 100
CONTROL_HZ = 50
SENSOR_HZ = 50
GPS_HZ = 5
SLOW_HZ = 10

SIM_PARAMS = [*sim_specs("b747")]


def lateral_design_model(plant: B747Lateral):
    """The plant linearised about wings-level cruise with the surface positions as inputs:
    (A, B) for the controller design, from the plant's own derivatives."""

    def f(t, x4, u2):
        x = plant.initial_state()
        x[0:4] = list(x4)
        x[7], x[8] = u2[0], u2[1]
        return plant.derivatives(t, x, [0.0] * 7)[0:4]

    sys = linearize(
        f, [0.0] * 4, [0.0, 0.0], ("v_mps", "p_rads", "r_rads", "phi_rad"), ("da_rad", "dr_rad"), name="b747_lateral"
    )
    return np.asarray(sys.A), np.asarray(sys.B)


class B747Vehicle(SimVehicleBase):
    """A 747 SITL in one process: `run_for(seconds)`, or attach a MAVLink server."""

    SIM_VEHICLE = "b747"

    MAV_TYPE = 1  # MAV_TYPE_FIXED_WING
    FORM = "published"

    def param_specs(self) -> list:
        ident = [ctrl_type_spec() if s.name == "CTRL_TYPE" else s for s in identity_params(CTRL_DOC, 2)]
        return [
            *ident,
            *gcs_params(failsafe=PlanePolicy),
            *b747_specs(),
            *STREAM_PARAMS,
            *SIM_PARAMS,
            *can_params(CONTROL_HZ),
            *plane_fence_rally_params(),  # last, so the older parameters keep their indexes
        ]

    def build(self) -> None:
        heading_rad = math.radians(self.home[3])
        pset = SEED_003 if self.FORM == "published" else SEED_003_CONSISTENT
        self.home = (self.home[0], self.home[1], pset.alt_msl_m, self.home[3])
        rg, ra, rv, rgps, rw = self.rngs(self.seed, 5)
        p = self.params
        self.plant = B747Lateral(pset)
        self.x = self.plant.initial_state(heading_rad)
        self.u = [0.0] * 7
        self.gyro = RateGyro(rg, SENSOR_HZ, noise_rads=math.radians(p["SIM_GYR_RND"]))
        self.ahrs = Ahrs(ra, SENSOR_HZ, math.radians(p["SIM_AHRS_RND"]), math.radians(2 * p["SIM_AHRS_RND"]))
        self.vane = SideslipVane(rv, SENSOR_HZ, math.radians(p["SIM_BETA_RND"]))
        self.gps = Gps(
            rgps, self.home[:3], GPS_HZ, noise_m=p["SIM_GPS_NOISE"], vel_noise_mps=p["SIM_GPS_VNOISE"], lock_time_s=0.0
        )
        self.wind = Wind(rw, p["SIM_WIND_SPD"], p["SIM_WIND_DIR"], p["SIM_WIND_TURB"])
        self.truth = Truth()
        p.subscribe("SIM_", self.apply_sim_param)
        A, B = lateral_design_model(self.plant)
        self.stack = B747Stack(
            p,
            CONTROL_HZ,
            A,
            B,
            (pset.aileron_max_rad, pset.rudder_max_rad),
            self.home[0],
            self.home[1],
            self.home[2],
            pset.u0_mps,
            heading_rad,
        )
        self.schedule(PHYSICS_HZ, CONTROL_HZ, [("sensors", SENSOR_HZ, self._sensors), ("gps", GPS_HZ, self._gps)])

    BANNER = (
        "ArduPlane V4.5.0 (mavsitl emulator)",
        "Seed 003 Boeing 747 lateral model ({v.FORM})",
        "Cruise {v.plant.params.u0_mps:g} m/s at {v.home[2]:.0f} m MSL, sim seed {v.seed}",
    )

    def messages(self, server):
        from autopilot.mavlink.messages import VehicleMessages

        class B747Messages(VehicleMessages):
            LAW_NUMBERS = {"pid": 0, "lqr": 1, "pp": 2, "manual": 3}  # CTRL_TYPE 2 is pole placement

        return B747Messages(self.stack, server)

    def attach_can(self, bus):
        """Mirror aileron and rudder (-1..1 of travel) as DroneCAN actuator commands."""
        from autopilot.sitl.can_attach import attach_can_mirror

        return attach_can_mirror(self, bus, CONTROL_HZ, servos=lambda: self.stack.outputs)

    # -- tasks -------------------------------------------------------------------------------
    def _sensors(self, now_us: int) -> None:
        x, u, c = self.x, self.u, self.stack
        c.feed_gyro(self.gyro.sample(now_us, x[1], x[2]))
        c.feed_attitude(self.ahrs.sample(now_us, x[3], x[4]))
        c.feed_air(self.vane.sample(now_us, self.plant.airspeed_mps(x, u), self.plant.sideslip_rad(x, u)))

    def _gps(self, now_us: int) -> None:
        t = self.truth
        vn, ve = self.plant.ground_velocity_ne(self.x, self.u)
        t.pos_ned_m = (self.x[5], self.x[6], 0.0)
        t.vel_ned_mps = (vn, ve, 0.0)
        s = self.gps.sample(now_us, t)
        if s is not None:
            self.stack.feed_gps(s)

    def _control(self, now_us: int) -> None:
        da, dr = self.stack.update(now_us)
        self.u[0] = da * self.plant.params.aileron_max_rad
        self.u[1] = dr * self.plant.params.rudder_max_rad

    def _slow(self, now_us: int) -> None:
        wn, we, _wd = self.wind.update(1.0 / SLOW_HZ)
        to = math.radians(self.wind.from_deg + 180.0)
        sn, se = self.wind.speed_mps * math.cos(to), self.wind.speed_mps * math.sin(to)
        psi = self.x[4]
        self.u[2] = (wn - sn) * -math.sin(psi) + (we - se) * math.cos(psi)  # lateral gust v_g
        self.u[5], self.u[6] = wn, we

    def _physics(self, now_us: int) -> None:
        self.x = self.plant.step(now_us * 1e-6, self.x, self.u, 1.0 / PHYSICS_HZ)

    def use_compiled_physics(self) -> bool:
        """The numba-compiled physics step (plants/common/kernels.py) and state-feedback tick
        (autopilot/vehicles/b747/law_kernel.py), each bit-identical to the Python one; True if
        both are in use."""
        from plants.common import compiled

        kern = compiled.kernel("autopilot.vehicles.b747.law_kernel")
        law = kern is not None and self.stack.ctl.use_compiled(kern)
        return compiled.use_compiled_step(self.plant) and law

    # -- truth vs estimate -------------------------------------------------------------------
    def truth_pose(self) -> tuple[float, float, float, float, float, float]:
        """(north m, east m, up m) from home and (roll, pitch, yaw) rad."""
        return (self.x[5], self.x[6], 0.0, self.x[3], 0.0, self.x[4])

    def estimation_error(self) -> tuple[float, float, float] | None:
        c = self.stack
        if not c.est.position_ok:
            return None
        n, e = c.nav.pos_ne_m
        horiz = math.hypot(n - self.x[5], e - self.x[6])
        att = max(abs(wrap_pi(c.est.euler_rad[0] - self.x[3])), abs(wrap_pi(c.est.euler_rad[2] - self.x[4])))
        return horiz, 0.0, att

    def truth_ne_of(self, lat: float, lon: float) -> tuple[float, float]:
        return geodetic_to_ne(self.home[0], self.home[1], lat, lon)


class B747ConsistentVehicle(B747Vehicle):
    """The dimensionally consistent model (digest §2.6): unstable open-loop Dutch roll; gains
    are re-designed for it from its own linearisation."""

    FORM = "consistent"
