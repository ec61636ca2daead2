"""SimVehicle: wires the seed 002 plant, its sensors, wind and battery to the Copter flight
stack on one Scheduler. Tick order at each time t (all tasks that are due):
sensors sample truth at t -> estimator -> control (modes, cascade, mixer) -> sinks ->
physics integrates t -> t + 1/SIM_RATE_HZ s (1200 Hz by default) with the new motor commands.
SIM_RATE_HZ (as ArduPilot's) is read when the vehicle is built: a lower physics rate, down to
the 400 Hz control rate, runs faster; a value that is not a multiple of 400 is refused."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field

from autopilot.control.deferred import Deferred
from autopilot.estimation import Estimator
from autopilot.frames import quat_to_euler, wrap_pi
from autopilot.mavlink.services.telemetry import STREAM_PARAMS
from autopilot.params import ParamError
from autopilot.sitl.base import BARO_HZ, GPS_HZ, MAG_HZ, SLOW_HZ, SimVehicleBase
from autopilot.sitl.can_attach import attach_can_mirror, can_params
from autopilot.sitl.sim_params import sim_spec, sim_specs
from autopilot.vehicles.copter.params import COPTER_PARAMS
from autopilot.vehicles.copter.stack import Copter
from plants.common.battery import Battery
from plants.common.sensors import Truth
from plants.copter.model import Quadcopter

PHYSICS_HZ = 1200  # SIM_RATE_HZ's default
CONTROL_HZ = 400
IMU_HZ = 400
SENSOR_HZ = (IMU_HZ, BARO_HZ, GPS_HZ, MAG_HZ)

# SIM_RATE_HZ came last: the parameters before it keep their indices
SIM_PARAMS = [*sim_specs("copter"), *can_params(), sim_spec("copter", "SIM_RATE_HZ")]


def physics_rate_hz(value: float) -> int:
    """SIM_RATE_HZ as the scheduler's base rate; ParamError unless a multiple of CONTROL_HZ
    (every task's rate must divide the base rate)."""
    hz = int(value)
    if hz != value or hz < CONTROL_HZ or hz % CONTROL_HZ:
        raise ParamError(f"SIM_RATE_HZ {value:g}: the physics rate must be a multiple of {CONTROL_HZ} Hz")
    return hz


@dataclass
class EstimationErrorLog:
    """Truth minus estimate, sampled at SLOW_HZ once the estimator has a position."""

    rows: list[tuple[float, float, float, float]] = field(default_factory=list)  # t, horiz, vert, att

    def max(self, col: int) -> float:
        return max((r[col] for r in self.rows), default=0.0)


class SimVehicle(SimVehicleBase):
    """A quadcopter SITL in one process: call `run_for(seconds)` or attach a MAVLink server."""

    SIM_VEHICLE = "copter"

    MAV_TYPE = 2  # MAV_TYPE_QUADROTOR

    def param_specs(self) -> list:
        return [*COPTER_PARAMS, *STREAM_PARAMS, *SIM_PARAMS]

    def build(self) -> None:
        rngs = self.rngs(self.seed, 5)
        self.plant = Quadcopter()
        self.x = self.plant.initial_state(math.radians(self.home[3]))
        self.u = [0.0] * 7
        self.truth = Truth()
        p = self.params
        self.build_3d_sensors(rngs, SENSOR_HZ)
        self.battery = Battery(full_v=p["SIM_BATT_VOLTAGE"])
        p.subscribe("SIM_", self.apply_sim_param)
        self.stack = self.copter = Copter(
            p,
            self.plant.layout,
            Estimator(imu_rate_hz=IMU_HZ),
            CONTROL_HZ,
            lqr=Deferred(self._build_lqr),
            sfb=Deferred(self._build_sfb),
        )
        self.est_error = EstimationErrorLog()
        p.subscribe("SIM_RATE_HZ", lambda n, v: physics_rate_hz(v))
        self.physics_hz = physics_rate_hz(p["SIM_RATE_HZ"])
        self._dt = 1.0 / self.physics_hz
        self.schedule(self.physics_hz, CONTROL_HZ, self.sensor_tasks_3d(SENSOR_HZ))

    BANNER = (
        "ArduCopter V4.5.0 (mavsitl emulator)",
        "Frame: {v.copter.layout.name}",
        "Seed 002 quadcopter, sim seed {v.seed}",
    )

    def prepare(self) -> None:
        """Before the first tick: with CTRL_TYPE 1 (2) at start the LQR (SFB) flies from the first
        takeoff, so it is designed now rather than in the warm-up thread (the run's timing
        against a GCS stays as it was with the design at construction)."""
        if self.params["CTRL_TYPE"] == 1:
            self.copter.lqr.get()
        elif self.params["CTRL_TYPE"] == 2:
            self.copter.sfb.get()

    def warm_up(self) -> None:
        """What a first CTRL_TYPE 1 would otherwise wait for: the LQR design (and the
        navigation filter's library, which the CLI also preloads from its start). The CLI runs
        this in a background thread once the first HEARTBEAT is out; the results do not
        depend on when it runs."""
        import filterpy.kalman  # noqa: F401

        try:
            self.copter.lqr.get()
        except Exception as exc:  # reported again when CTRL_TYPE 1 asks for the LQR
            print(f"warning: LQR design failed: {exc}", file=sys.stderr)

    def use_compiled_physics(self) -> bool:
        """The numba-compiled physics step (Quadcopter.use_compiled_step), the estimator's
        attitude step, navigation-filter predict and update (autopilot/navfilter_kernel.py, as
        the airship's) and the inner control loop (autopilot/control/cascade.py), each
        bit-identical to the Python one; True if all are in use."""
        from autopilot.control import cascade
        from plants.common import compiled

        step = self.plant.use_compiled_step()
        kern = compiled.kernel("autopilot.navfilter_kernel")
        nav = kern is not None and self.copter.estimator.use_compiled_filter(kern)
        kern = compiled.kernel("autopilot.control.cascade_kernel")
        inner = kern is not None and cascade.use_kernel(self.copter, kern)
        return step and nav and inner

    def _build_lqr(self):
        """The hover LQR, designed from this plant's own trim and linearisation (on first
        use, see Deferred)."""
        from autopilot.control.lqr_flight import HoverLqr
        from autopilot.sitl.lqr_models import quad_hover_model
        from autopilot.vehicles.copter.params import LQR_Q_NAMES, LQR_R_NAMES

        model = quad_hover_model(self.plant.params)
        p = self.params
        return HoverLqr(
            model.sys,
            model.u_trim,
            p["MOT_SPIN_MIN"],
            1.0,
            1.0 / CONTROL_HZ,
            [p[n] for n in LQR_Q_NAMES],
            [p[n] for n in LQR_R_NAMES],
        )

    def _build_sfb(self):
        """Seed 002's SFB-Fuzzy law, K designed on the same trim and linearisation."""
        from autopilot.control.sfb_fuzzy import SfbFuzzy
        from autopilot.sitl.lqr_models import quad_hover_model

        q = self.plant.params
        model = quad_hover_model(q)
        return SfbFuzzy(
            model.sys,
            model.u_trim,
            self.params["MOT_SPIN_MIN"],
            1.0,
            1.0 / CONTROL_HZ,
            q.mass_kg,
            q.arm_m,
            q.ixx_kgm2,
            q.iyy_kgm2,
            q.gravity_mps2,
        )

    def attach_can(self, bus):
        """Mirror the motor outputs on a python-can bus as DroneCAN (a sink: it never steers)."""
        return attach_can_mirror(self, bus, CONTROL_HZ, motors=lambda: self.copter.outputs)

    # -- tasks -------------------------------------------------------------------------------
    def _refresh_truth(self) -> None:
        x, t = self.x, self.truth
        t.pos_ned_m = (x[0], x[1], x[2])
        t.vel_ned_mps = (x[3], x[4], x[5])
        t.q_ned_frd = (x[6], x[7], x[8], x[9])
        t.rates_frd_rads = (x[10], x[11], x[12])
        t.specific_force_frd = self.plant.specific_force_frd(x, self.u)

    def _control(self, now_us: int) -> None:
        out = self.copter.update(now_us)
        self.u[0:4] = out

    def _slow(self, now_us: int) -> None:
        dt = 1.0 / SLOW_HZ
        w = self.wind.update(dt)
        self.u[4:7] = w
        self.step_battery(now_us, self.u[0:4], dt)
        self._log_estimation_error(now_us)

    def _physics(self, now_us: int) -> None:
        self.x = self.plant.step(now_us * 1e-6, self.x, self.u, self._dt)

    # -- truth vs estimate -------------------------------------------------------------------
    def truth_pose(self) -> tuple[float, float, float, float, float, float]:
        """Truth for logs: (north m, east m, up m) from home and (roll, pitch, yaw) rad."""
        x = self.x
        return (x[0], x[1], -x[2], *quat_to_euler(x[6:10]))

    def estimation_error(self) -> tuple[float, float, float] | None:
        """(horizontal m, vertical m, attitude rad) of the estimate against truth."""
        est = self.estimate_from_home()
        if est is None:
            return None
        n, ea, alt = est
        horiz = math.hypot(n - self.x[0], ea - self.x[1])
        vert = abs((self.home[2] - self.x[2]) - alt)
        tr = quat_to_euler(self.x[6:10])
        att = max(abs(wrap_pi(a - b)) for a, b in zip(tr, self.copter.est.euler_rad))
        return horiz, vert, att

    def _log_estimation_error(self, now_us: int) -> None:
        if self.copter.est.position_ok:
            err = self.estimation_error()
            if err is not None:
                self.est_error.rows.append((now_us * 1e-6, *err))
