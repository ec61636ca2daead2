"""The multicopter flight stack: arming, GCS commands, the targets the modes set, takeoff and
landing, and the fast loop (the cascade or the LQR, then the mixer). It is the composition of
small parts the modes use, as ArduCopter splits them: waypoint navigation (guidance.py), pilot
input (pilot.py), the land detector, the failsafes, the PID/LQR law switch (laws.py) and the
mission callbacks (mission.py). It sees sensor samples and GCS requests only, never truth or
sockets.

Command methods return (MAV_RESULT, text): the MAVLink command service sends the result in
COMMAND_ACK and the text (if any) as a STATUSTEXT."""

from __future__ import annotations

import math

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.airframe import RotorLayout
from autopilot.control import cascade
from autopilot.control.attitude import AttitudeController
from autopilot.control.position import PositionController
from autopilot.estimation import NAV_DIVIDER, Estimate, Estimator
from autopilot.frames import geodetic_to_ne, wrap_pi
from autopilot.hal import Vec3
from autopilot.mixer import Mixer
from autopilot.params import ParamStore
from autopilot.stack import (
    ACCEPTED,
    DENIED,
    FAILED,
    IN_AIR,
    INFO,
    LANDING,
    ON_GROUND,
    TAKEOFF,
    EstimatorFeeds,
    FlightStack,
)
from autopilot.vehicles.copter import modes as md
from autopilot.vehicles.copter.failsafe import CopterFailsafes
from autopilot.vehicles.copter.guidance import WaypointNav
from autopilot.vehicles.copter.land_detector import LandDetector
from autopilot.vehicles.copter.laws import LawSwitch, attitude_gains, position_gains
from autopilot.vehicles.copter.mission import CopterMission
from autopilot.vehicles.copter.pilot import PilotInput

GUIDED_DIRECT_M = 3.0  # a GUIDED position target this close to the last one is tracked directly


class Copter(EstimatorFeeds, FlightStack):
    """One multicopter autopilot. Feed samples, call `update` at the control rate."""

    MODES = md.MODES
    ROLES = {"AUTO": md.AUTO, "GUIDED": md.GUIDED, "LOITER": md.LOITER, "RTL": md.RTL, "LAND": md.LAND}
    INITIAL_MODE = md.STABILIZE
    VEHICLE_NAME = "copter"
    COMMANDS = mc.COPTER  # the mission commands it flies (autopilot.mission_commands)

    def __init__(
        self,
        params: ParamStore,
        layout: RotorLayout,
        estimator: Estimator,
        control_rate_hz: int = 400,
        lqr=None,
        sfb=None,
    ) -> None:
        super().__init__(params, control_rate_hz)
        self.lqr = lqr  # HoverLqr or None (then CTRL_TYPE 1 is refused)
        self.sfb = sfb  # SfbFuzzy or None (then CTRL_TYPE 2 is refused)
        self.vel_ref = [0.0, 0.0, 0.0]
        self.acc_ref = (0.0, 0.0)
        self.layout = layout
        self.estimator = estimator
        self.mixer = Mixer(layout)
        self.inner_step = cascade.python_step  # the loop after the mode; cascade.use_kernel swaps it
        self.att = AttitudeController(attitude_gains(params))
        self.pos = PositionController(position_gains(params))
        self.laws = LawSwitch(self)  # subscribes to ATC_, PSC_, CTRL_TYPE, LQR_
        self.est: Estimate = estimator.estimate()
        self.auto = mi.MissionEngine(self, CopterMission(self))
        self.rtl = md.RtlController()
        self.outputs = [0.0] * len(layout.rotors)
        # targets
        self.yaw_rate_ff = 0.0
        self.z_mode = "idle"
        self._throttle_cmd = 0.0
        self.vd_target = 0.0
        self.guided_velocity: tuple[float, float, float] | None = None
        self.guided_velocity_us = 0
        self.guided_pos_ff = (0.0, 0.0, 0.0)
        self.guided_pos_ff_us = 0
        self.speed_override_mps = 0.0
        self.wpnav = WaypointNav(self)
        self.pilot = PilotInput(self)
        self.land_detector = LandDetector(self)
        self.copter_failsafes = CopterFailsafes(self)  # EKF and RC; self.failsafes (GCS, battery) is FlightStack's
        self._takeoff_alt_d: float | None = None
        self.landing = False
        self._nav_count = 0

    # -- geometry helpers ----------------------------------------------------------------------
    def item_target_ned(self, item: mi.MissionItem, keep_alt: bool = False) -> tuple[float, float, float]:
        o = self.est.origin
        cur = self.est.pos_ned_m
        if item.has_position and o is not None:
            n, e = geodetic_to_ne(o[0], o[1], item.lat_deg, item.lon_deg)
        else:
            n, e = self.pos_target_ned[0], self.pos_target_ned[1]
        if keep_alt:
            d = self.pos_target_ned[2]
        elif item.frame in mi.ABSOLUTE_FRAMES and o is not None:
            d = o[2] - item.alt_m
        elif item.alt_m == 0.0 and item.command == mi.NAV_LOITER_TIME:
            d = cur[2]
        else:
            d = self.home_ned()[2] - item.alt_m
        return (n, e, d)

    # -- arming ------------------------------------------------------------------------------
    def prearm_failure(self) -> str | None:
        why = super().prearm_failure()
        if why:
            return why
        e = self.est
        if abs(e.euler_rad[0]) > math.radians(25) or abs(e.euler_rad[1]) > math.radians(25):
            return "PreArm: Leaning"
        if self.battery.voltage_v < self.params["BATT_ARM_VOLT"]:
            return f"PreArm: Battery below {self.params['BATT_ARM_VOLT']:.1f}V"
        if self.mode.pilot_mode and self.rc[2] > 1100:
            return "Arm: Throttle too high"
        return None

    def on_armed(self) -> None:
        self.landed = True
        self.land_detector.landed_timer_s = 0.0
        self.yaw_t = self.est.euler_rad[2]
        self.hold_current_position()
        self.att.reset()
        self.pos.reset_xy()
        self.pos.reset_z()

    def on_disarmed(self) -> None:
        self.landed = True
        self._takeoff_alt_d = None
        self.landing = False

    def on_mode_changed(self, old: md.Mode, new: md.Mode) -> None:
        self.landing = self.landing and new.number == md.LAND

    # -- commands ----------------------------------------------------------------------------
    def takeoff(self, alt_m: float) -> tuple[int, str | None]:
        if not math.isfinite(alt_m) or not 0.5 <= alt_m <= 1000.0:
            return DENIED, "Takeoff: altitude must be 0.5..1000 m"
        if self.mode.number != md.GUIDED:
            return FAILED, f"Takeoff: not in GUIDED (mode {self.mode.name})"
        if not self.armed:
            return FAILED, "Takeoff: vehicle not armed"
        if not self.landed:
            return FAILED, "Takeoff: already flying"
        self.takeoff_start(alt_m)
        return ACCEPTED, None

    def validate_item(self, item: mi.MissionItem) -> None:
        """ArduCopter's mission command set (autopilot.mission_commands.COPTER)."""
        mc.COPTER.validate(item)

    def pause_continue(self, pause: bool) -> tuple[int, str | None]:
        if not (self.in_auto() and self.auto.started and not self.auto.done):
            return FAILED, "Pause/continue: no mission running in AUTO"
        return self.auto.commands.pause(pause)

    def start_landing_sequence(self) -> tuple[int, str | None]:
        if not self.armed or self.landed:
            return FAILED, "Land start: not flying"
        if not self.in_auto():
            res, text = self.set_role("AUTO")
            if res != ACCEPTED:
                return res, text
        index = self.auto.commands.land_start_index()
        if index is None:
            return FAILED, "Land start: no DO_LAND_START in the mission"
        self.auto.started = True
        self.auto.done = False
        self.auto.commands.paused = False
        self.auto.begin(index)
        return ACCEPTED, "Landing sequence start"

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        if not math.isfinite(speed_mps) or not 0.2 <= speed_mps <= 20.0:
            return DENIED, "Change speed: 0.2..20 m/s"
        self.speed_override_mps = speed_mps
        self.say(INFO, f"Speed set to {speed_mps:.1f} m/s")
        return ACCEPTED, None

    def guided_position(
        self, n: float, e: float, d: float, yaw: float | None = None, vel_ff_ned: Vec3 | None = None
    ) -> tuple[int, str | None]:
        """Fly to a NED point. A target far from the current one is flown as a straight leg;
        a near one, or one sent with a velocity (a streamed trajectory), becomes the position
        target at once with that velocity as feed-forward, as ArduCopter's GUIDED does."""
        if self.mode.number != md.GUIDED:
            return FAILED, "Guided target ignored: not in GUIDED"
        if not all(math.isfinite(v) for v in (n, e, d)):
            return DENIED, "Guided target: non-finite position"
        if math.hypot(n - self.est.pos_ned_m[0], e - self.est.pos_ned_m[1]) > 10000.0:
            return DENIED, "Guided target: more than 10 km away"
        self.guided_velocity = None
        if yaw is not None and math.isfinite(yaw):
            self.yaw_t = wrap_pi(yaw)
        if self.landed:
            return FAILED, "Guided target: take off first"
        if vel_ff_ned is not None and not all(math.isfinite(v) and abs(v) <= 30.0 for v in vel_ff_ned):
            return DENIED, "Guided target: velocity must be finite and within 30 m/s"
        t = self.pos_target_ned
        near = math.sqrt((n - t[0]) ** 2 + (e - t[1]) ** 2 + (d - t[2]) ** 2) < GUIDED_DIRECT_M
        if vel_ff_ned is not None or (near and self.wpnav.leg is None):
            self.wpnav.clear()
            self.pos_target_ned = [n, e, d]
            self.guided_pos_ff = vel_ff_ned or (0.0, 0.0, 0.0)
            self.guided_pos_ff_us = self.now_us
        else:
            self.wpnav.start((n, e, d))
        return ACCEPTED, None

    def guided_velocity_ned(self, vn: float, ve: float, vd: float) -> tuple[int, str | None]:
        if self.mode.number != md.GUIDED:
            return FAILED, "Guided velocity ignored: not in GUIDED"
        if not all(math.isfinite(v) for v in (vn, ve, vd)) or max(abs(vn), abs(ve), abs(vd)) > 30.0:
            return DENIED, "Guided velocity: must be finite and within 30 m/s"
        if self.landed:
            return FAILED, "Guided velocity: take off first"
        self.guided_velocity = (vn, ve, vd)
        self.guided_velocity_us = self.now_us
        return ACCEPTED, None

    # -- target helpers used by modes ---------------------------------------------------------
    def hold_current_position(self) -> None:
        p = self.est.pos_ned_m
        self.pos_target_ned = [p[0], p[1], p[2]]
        self.wpnav.clear()
        self.yaw_rate_ff = 0.0

    def hold_current_altitude(self) -> None:
        self.pos_target_ned[2] = self.est.pos_ned_m[2]

    def hold_yaw_with_rate(self, yaw_rate: float, dt_s: float) -> None:
        self.yaw_rate_ff = yaw_rate
        if yaw_rate != 0.0:
            self.yaw_t = wrap_pi(self.yaw_t + yaw_rate * dt_s)

    def set_attitude_target(self, roll: float, pitch: float) -> None:
        self.roll_t, self.pitch_t = roll, pitch

    def throttle_direct(self, thr: float) -> None:
        self.z_mode = "throttle"
        self._throttle_cmd = thr
        if self.landed and self.armed and thr > self.params["MOT_THST_HOVER"] * 0.5:
            self.landed = False

    def climb_at(self, rate_up_mps: float, dt_s: float) -> None:
        if self.landed:
            if rate_up_mps > 0.0 and self.armed and self.mode.pilot_mode:
                self.landed = False
                self.pos_target_ned[2] = self.est.pos_ned_m[2]
            else:
                self.z_mode = "idle"
                return
        self.pos_target_ned[2] -= rate_up_mps * dt_s
        # keep the target within reach so releasing the stick stops promptly
        err = self.pos_target_ned[2] - self.est.pos_ned_m[2]
        if abs(err) > 2.0:
            self.pos_target_ned[2] = self.est.pos_ned_m[2] + math.copysign(2.0, err)
        self.z_mode = "vel"
        self.vel_ref[2] = -rate_up_mps
        self.vd_target = self.pos.z_velocity_for(
            self.est.pos_ned_m[2], self.pos_target_ned[2], -rate_up_mps, *self._z_speed_limits()
        )

    def climb_to(self, pd_target: float, dt_s: float, vel_ff_d: float = 0.0) -> None:
        self.vel_ref[2] = vel_ff_d
        if self.landed:
            self.z_mode = "idle"
            return
        self.z_mode = "vel"
        self.vd_target = self.pos.z_velocity_for(self.est.pos_ned_m[2], pd_target, vel_ff_d, *self._z_speed_limits())

    def _z_speed_limits(self) -> tuple[float, float]:
        p = self.params
        return p["WPNAV_SPEED_UP"] / 100.0, p["WPNAV_SPEED_DN"] / 100.0

    def move_position_target(self, vn: float, ve: float, dt_s: float, tracking: bool = False) -> None:
        t = self.pos_target_ned
        t[0] += vn * dt_s
        t[1] += ve * dt_s
        if not tracking and vn == 0.0 and ve == 0.0:
            return
        # do not let the target run away from the vehicle
        p = self.est.pos_ned_m
        dn, de = t[0] - p[0], t[1] - p[1]
        d = math.hypot(dn, de)
        if d > 5.0:
            t[0], t[1] = p[0] + dn * 5.0 / d, p[1] + de * 5.0 / d

    def fly_to_target(self, dt_s: float, vel_ff=(0.0, 0.0), accel_ff=(0.0, 0.0), speed_max: float = 0.0) -> None:
        e = self.est
        self.vel_ref[0], self.vel_ref[1] = vel_ff[0], vel_ff[1]
        self.acc_ref = accel_ff
        if self.landed:
            self.roll_t = self.pitch_t = 0.0
            return
        if self.laws.lqr_wanted():
            return  # the LQR flies the position target directly
        self.roll_t, self.pitch_t = self.pos.update_xy(
            e.pos_ned_m,
            e.vel_ned_mps,
            e.euler_rad[2],
            self.pos_target_ned,
            vel_ff,
            dt_s,
            speed_max_mps=speed_max,
            accel_ff_ne=accel_ff,
        )

    def hold_on_ground_or_position(self, dt_s: float) -> None:
        if self.landed:
            self.z_mode = "idle"
            self.roll_t = self.pitch_t = 0.0
            return
        self.fly_to_target(dt_s)
        self.climb_to(self.pos_target_ned[2], dt_s)

    def distance_from_target(self) -> float:
        p, t = self.est.pos_ned_m, self.pos_target_ned
        return math.sqrt((t[0] - p[0]) ** 2 + (t[1] - p[1]) ** 2 + (t[2] - p[2]) ** 2)

    def nav_output(self) -> tuple[float, float, float, float, float, float]:
        out = super().nav_output()
        if self.wpnav.active:
            out = (*out[:4], self.wpnav.distance_to_end(), out[5])
        return out

    def _reset_controllers(self) -> None:
        self.law = "idle"
        if self.lqr is not None:
            self.lqr.reset()
        self.att.reset()
        self.pos.reset_xy()
        self.pos.reset_z()
        self.yaw_t = self.est.euler_rad[2]

    # -- takeoff and landing ------------------------------------------------------------------
    def takeoff_start(self, alt_m: float) -> None:
        self.hold_current_position()
        self._takeoff_alt_d = self.home_ned()[2] - alt_m
        self.landed = False
        self.landing = False
        self.pos.reset_z(self.params["MOT_SPIN_MIN"])
        self.say(INFO, f"Takeoff to {alt_m:.1f} m")

    def takeoff_run(self, dt_s: float) -> bool:
        """Climb towards the takeoff altitude; False once it is reached (or none is set)."""
        if self._takeoff_alt_d is None:
            return False
        target = self._takeoff_alt_d
        self.pos_target_ned[2] = max(target, self.pos_target_ned[2] - self._z_speed_limits()[0] * dt_s)
        self.fly_to_target(dt_s)
        self.climb_to(
            self.pos_target_ned[2],
            dt_s,
            vel_ff_d=-self._z_speed_limits()[0] if self.pos_target_ned[2] > target else 0.0,
        )
        if self.est.pos_ned_m[2] <= target + 0.3:
            self._takeoff_alt_d = None
            self.pos_target_ned[2] = target
            return False
        return True

    def land_start(self) -> None:
        self.landing = True
        self.wpnav.clear()
        p = self.est.pos_ned_m
        self.pos_target_ned[0], self.pos_target_ned[1] = p[0], p[1]
        self.say(INFO, "Landing")

    def land_run(self, dt_s: float) -> None:
        if self.landed:
            self.z_mode = "idle"
            return
        p = self.params
        alt = self.alt_above_home_m()
        high = (p["LAND_SPEED_HIGH"] or p["WPNAV_SPEED_DN"]) / 100.0
        rate = high if alt > p["LAND_ALT_LOW"] / 100.0 else p["LAND_SPEED"] / 100.0
        if self.est.position_ok:
            self.fly_to_target(dt_s)
        else:  # no position: land level, drifting with the wind
            self.roll_t = self.pitch_t = 0.0
        self.z_mode = "vel"
        self.vd_target = rate
        self.vel_ref[2] = rate
        # the height target descends at the landing rate and may run up to 2 m below the
        # vehicle: after touchdown that error drives a state-feedback law (LQR) to idle
        d = self.est.pos_ned_m[2]
        self.pos_target_ned[2] = min(max(self.pos_target_ned[2] + rate * dt_s, d - 0.5), d + 2.0)

    # -- the fast loop -----------------------------------------------------------------------
    def update(self, now_us: int) -> list[float]:
        """Run the mode (every NAV_DIVIDER calls), the cascade and the mixer; returns motor
        thrust fractions. Navigation (mode logic, position and velocity loops) runs at
        control rate / NAV_DIVIDER, as ArduCopter 3.x ran its position controller at 100 Hz;
        the vertical acceleration loop, attitude and rate loops and the mixer run every call
        (`inner_step`: autopilot/control/cascade.py)."""
        self.now_us = now_us
        self.est = self.estimator.estimate()
        dt = self.dt
        if self.home is None and self.est.position_ok:
            self.home = self.position_geodetic()  # as ArduPilot: home at the first good fix
            self.say(INFO, "Home set at first position fix")
        if self._nav_count == 0:
            self.copter_failsafes.check()
            self.housekeeping(now_us)
            self.z_mode = "idle"
            self.mode.run(self, dt * NAV_DIVIDER)
        self._nav_count = (self._nav_count + 1) % NAV_DIVIDER
        n = len(self.outputs)
        if not self.armed:
            self.outputs = [0.0] * n
            self.throttle_out = 0.0
            self._reset_controllers()
            return self.outputs
        if self.landed and self.z_mode in ("idle", "vel"):
            spin = self.params["MOT_SPIN_ARM"]
            self.outputs = [spin] * n
            self.throttle_out = 0.0
            self._reset_controllers()
            self.land_detector.auto_disarm(dt)
            return self.outputs
        e = self.est
        if self.laws.lqr_wanted():
            law = self.laws.state_law()
            if self.law != self.laws.state_law_name():
                self.laws.enter_lqr()
            out = law.update(e, self.pos_target_ned, self.vel_ref, self.yaw_t, self.acc_ref)
            spin_min = self.params["MOT_SPIN_MIN"]
            self.outputs = [max(v, spin_min) for v in out]
            self.throttle_out = sum(self.outputs) / len(self.outputs)
            self.land_detector.update(
                dt, saturated_low=bool(law.ctrl.saturated.all() and max(self.outputs) <= spin_min + 1e-9)
            )
            return self.outputs
        if self.law != "pid":
            self.laws.enter_pid()
        self.throttle_out = self.inner_step(self, e, dt)
        self.land_detector.update(dt)
        return self.outputs

    # -- state for telemetry ------------------------------------------------------------------
    @property
    def failsafe_active(self) -> bool:
        return self.copter_failsafes.active

    def force_land(self) -> None:
        """LAND even if the mode change is refused (failsafe.py's fallback)."""
        self.copter_failsafes.land()

    @property
    def landed_state(self) -> int:
        """MAV_LANDED_STATE: 1 on ground, 2 in air, 3 taking off, 4 landing."""
        if self.landed:
            return ON_GROUND
        if self._takeoff_alt_d is not None:
            return TAKEOFF
        if self.landing:
            return LANDING
        return IN_AIR
