"""The multicopter flight stack: arming, modes, mission execution, the control cascade and
the mixer. It sees sensor samples and GCS requests only; it never sees truth or sockets.

Command methods return (MAV_RESULT, text): the MAVLink command service sends the result in
COMMAND_ACK and the text (if any) as a STATUSTEXT."""
from __future__ import annotations

import math

import numpy as np

from autopilot import mission as mi
from autopilot import modes as md
from autopilot.airframe import RotorLayout
from autopilot.control.attitude import AttitudeController, AttitudeGains, sqrt_controller
from autopilot.control.lqr import LqrDesignError
from autopilot.control.pid import PidGains
from autopilot.control.position import PositionController, PositionGains
from autopilot.copter_params import LQR_PRESETS, LQR_Q_NAMES, LQR_R_NAMES
from autopilot.estimation import Estimate, Estimator
from autopilot.frames import geodetic_to_ne, wrap_pi
from autopilot.mixer import ROLL_PITCH_SCALE, YAW_SCALE, Mixer
from autopilot.params import ParamError, ParamStore
from autopilot.stack import (ACCEPTED, CRITICAL, DENIED, FAILED, INFO, LANDING, NOTICE, ON_GROUND,
                             TAKEOFF, IN_AIR, EstimatorFeeds, FlightStack)

LAND_DETECT_S = 1.0
GRAVITY = 9.80665
NAV_DIVIDER = 4
GUIDED_DIRECT_M = 3.0   # a GUIDED position target this close to the last one is tracked directly
LEG_SPEED_GAIN = 2.0    # 1/s, leg speed error to acceleration


class Copter(EstimatorFeeds, FlightStack):
    """One multicopter autopilot. Feed samples, call `update` at the control rate."""

    MODES = md.MODES
    ROLES = {"AUTO": md.AUTO, "GUIDED": md.GUIDED, "LOITER": md.LOITER, "RTL": md.RTL, "LAND": md.LAND}
    INITIAL_MODE = md.STABILIZE
    VEHICLE_NAME = "copter"

    def __init__(self, params: ParamStore, layout: RotorLayout, estimator: Estimator,
                 control_rate_hz: int = 400, lqr=None) -> None:
        super().__init__(params, control_rate_hz)
        self.lqr = lqr                  # HoverLqr or None (then CTRL_TYPE 1 is refused)
        self._vel_ref = [0.0, 0.0, 0.0]
        self._acc_ref = (0.0, 0.0)
        self.layout = layout
        self.estimator = estimator
        self.mixer = Mixer(layout)
        self.att = AttitudeController(self._attitude_gains())
        self.pos = PositionController(self._position_gains())
        params.subscribe("ATC_", lambda n, v: self.att.set_gains(self._attitude_gains()))
        params.subscribe("PSC_", lambda n, v: self.pos.set_gains(self._position_gains()))
        params.subscribe("ANGLE_MAX", lambda n, v: self.pos.set_gains(self._position_gains()))
        params.subscribe("MOT_THST_HOVER", lambda n, v: self.pos.set_gains(self._position_gains()))
        params.subscribe("CTRL_TYPE", self._on_ctrl_type)
        params.subscribe("LQR_", self._on_lqr_param)
        self.est: Estimate = estimator.estimate()
        self.auto = md.AutoController()
        self.rtl = md.RtlController()
        self.outputs = [0.0] * len(layout.rotors)
        # targets
        self.yaw_rate_ff = 0.0
        self._z_mode = "idle"
        self._throttle_cmd = 0.0
        self._vd_target = 0.0
        self.guided_velocity: tuple[float, float, float] | None = None
        self.guided_velocity_us = 0
        self.guided_pos_ff = (0.0, 0.0, 0.0)
        self.guided_pos_ff_us = 0
        self.speed_override_mps = 0.0
        self._leg: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
        self._leg_s = 0.0
        self._leg_v = 0.0
        self._leg_a = 0.0
        self._takeoff_alt_d: float | None = None
        self._landing = False
        self._land_timer = 0.0
        self._landed_timer = 0.0
        self._nav_count = 0
        self._lqr_bulk = False

    # -- parameters -> gains ------------------------------------------------------------------
    def _attitude_gains(self) -> AttitudeGains:
        p = self.params
        rad = math.radians
        return AttitudeGains(
            ang_p=(p["ATC_ANG_RLL_P"], p["ATC_ANG_PIT_P"], p["ATC_ANG_YAW_P"]),
            accel_max_rads2=(rad(p["ATC_ACCEL_R_MAX"] / 100), rad(p["ATC_ACCEL_P_MAX"] / 100),
                             rad(p["ATC_ACCEL_Y_MAX"] / 100)),
            rate_max_rads=(rad(p["ATC_RATE_RP_MAX"]), rad(p["ATC_RATE_RP_MAX"]), rad(p["ATC_RATE_Y_MAX"])),
            rate=tuple(PidGains.from_params(p.group(f"ATC_RAT_{ax}_")) for ax in ("RLL", "PIT", "YAW")))

    def _position_gains(self) -> PositionGains:
        p = self.params
        v = p.group("PSC_VELXY_")
        a = p.group("PSC_ACCZ_")
        # ArduCopter 4.x units: VELXY IMAX in cm/s^2; ACCZ maps cm/s^2 to 0.1 % throttle
        vel = PidGains(v["P"], v["I"], v["D"], v["FF"], v["IMAX"] / 100.0, v["FLTT"], v["FLTE"], v["FLTD"])
        acc = PidGains(a["P"] * 0.1, a["I"] * 0.1, a["D"] * 0.1, a["FF"] * 0.1, a["IMAX"] / 1000.0,
                       a["FLTT"], a["FLTE"], a["FLTD"])
        return PositionGains(pos_xy_p=p["PSC_POSXY_P"], vel_xy=vel, pos_z_p=p["PSC_POSZ_P"],
                             vel_z_p=p["PSC_VELZ_P"], accel_z=acc,
                             accel_xy_max_mps2=p["PSC_ACC_XY_MAX"] / 100.0, accel_z_max_mps2=5.0,
                             angle_max_rad=math.radians(p["ANGLE_MAX"] / 100.0),
                             hover_throttle=p["MOT_THST_HOVER"])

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
        self._landed_timer = 0.0
        self.yaw_t = self.est.euler_rad[2]
        self.hold_current_position()
        self.att.reset()
        self.pos.reset_xy()
        self.pos.reset_z()

    def on_disarmed(self) -> None:
        self.landed = True
        self._takeoff_alt_d = None
        self._landing = False

    def on_mode_changed(self, old: md.Mode, new: md.Mode) -> None:
        self._landing = self._landing and new.number == md.LAND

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

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        if not math.isfinite(speed_mps) or not 0.2 <= speed_mps <= 20.0:
            return DENIED, "Change speed: 0.2..20 m/s"
        self.speed_override_mps = speed_mps
        self.say(INFO, f"Speed set to {speed_mps:.1f} m/s")
        return ACCEPTED, None

    def guided_position(self, n: float, e: float, d: float, yaw: float | None = None,
                        vel_ff_ned: tuple[float, float, float] | None = None) -> tuple[int, str | None]:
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
        if vel_ff_ned is not None or (near and self._leg is None):
            self._leg = None
            self.pos_target_ned = [n, e, d]
            self.guided_pos_ff = vel_ff_ned or (0.0, 0.0, 0.0)
            self.guided_pos_ff_us = self.now_us
        else:
            self.start_leg((n, e, d))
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
        self._leg = None
        self.yaw_rate_ff = 0.0

    def hold_current_altitude(self) -> None:
        self.pos_target_ned[2] = self.est.pos_ned_m[2]

    def pilot_throttle_curve(self) -> float:
        x = min(max((self.rc[2] - 1000) / 1000.0, 0.0), 1.0) if self.rc_fresh() else 0.0
        h = self.params["MOT_THST_HOVER"]
        return 2 * x * h if x < 0.5 else h + (x - 0.5) * 2 * (1.0 - h)

    def pilot_climb_rate(self) -> float:
        if not self.rc_fresh():
            return 0.0
        x = (self.rc[2] - 1500) / 500.0
        dz = 0.1
        if abs(x) < dz:
            return 0.0
        up = self.params["PILOT_SPEED_UP"] / 100.0
        dn = (self.params["PILOT_SPEED_DN"] or self.params["PILOT_SPEED_UP"]) / 100.0
        x = (abs(x) - dz) / (1 - dz) * (1 if x > 0 else -1)
        return x * (up if x > 0 else dn)

    def _sticks(self) -> tuple[float, float, float]:
        if not self.rc_fresh():
            return 0.0, 0.0, 0.0
        f = lambda v: max(-1.0, min(1.0, (v - 1500) / 500.0))
        return f(self.rc[0]), f(self.rc[1]), f(self.rc[3])

    def pilot_lean_and_yaw_rate(self) -> tuple[float, float, float]:
        r, p, y = self._sticks()
        amax = math.radians(self.params["ANGLE_MAX"] / 100.0)
        return r * amax, p * amax, y * math.radians(self.params["ATC_RATE_Y_MAX"])

    def pilot_velocity_and_yaw_rate(self) -> tuple[float, float, float]:
        r, p, y = self._sticks()
        v = self.params["LOIT_SPEED"] / 100.0
        fwd, right = -p * v, r * v
        yaw = self.est.euler_rad[2]
        return (fwd * math.cos(yaw) - right * math.sin(yaw), fwd * math.sin(yaw) + right * math.cos(yaw),
                y * math.radians(self.params["ATC_RATE_Y_MAX"]))

    def hold_yaw_with_rate(self, yaw_rate: float, dt_s: float) -> None:
        self.yaw_rate_ff = yaw_rate
        if yaw_rate != 0.0:
            self.yaw_t = wrap_pi(self.yaw_t + yaw_rate * dt_s)

    def set_attitude_target(self, roll: float, pitch: float) -> None:
        self.roll_t, self.pitch_t = roll, pitch

    def throttle_direct(self, thr: float) -> None:
        self._z_mode = "throttle"
        self._throttle_cmd = thr
        if self.landed and self.armed and thr > self.params["MOT_THST_HOVER"] * 0.5:
            self.landed = False

    def climb_at(self, rate_up_mps: float, dt_s: float) -> None:
        if self.landed:
            if rate_up_mps > 0.0 and self.armed and self.mode.pilot_mode:
                self.landed = False
                self.pos_target_ned[2] = self.est.pos_ned_m[2]
            else:
                self._z_mode = "idle"
                return
        self.pos_target_ned[2] -= rate_up_mps * dt_s
        # keep the target within reach so releasing the stick stops promptly
        err = self.pos_target_ned[2] - self.est.pos_ned_m[2]
        if abs(err) > 2.0:
            self.pos_target_ned[2] = self.est.pos_ned_m[2] + math.copysign(2.0, err)
        self._z_mode = "vel"
        self._vel_ref[2] = -rate_up_mps
        self._vd_target = self.pos.z_velocity_for(self.est.pos_ned_m[2], self.pos_target_ned[2],
                                                  -rate_up_mps, *self._z_speed_limits())

    def climb_to(self, pd_target: float, dt_s: float, vel_ff_d: float = 0.0) -> None:
        self._vel_ref[2] = vel_ff_d
        if self.landed:
            self._z_mode = "idle"
            return
        self._z_mode = "vel"
        self._vd_target = self.pos.z_velocity_for(self.est.pos_ned_m[2], pd_target, vel_ff_d,
                                                  *self._z_speed_limits())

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
        self._vel_ref[0], self._vel_ref[1] = vel_ff[0], vel_ff[1]
        self._acc_ref = accel_ff
        if self.landed:
            self.roll_t = self.pitch_t = 0.0
            return
        if self._lqr_wanted():
            return                      # the LQR flies the position target directly
        self.roll_t, self.pitch_t = self.pos.update_xy(
            e.pos_ned_m, e.vel_ned_mps, e.euler_rad[2], self.pos_target_ned, vel_ff, dt_s,
            speed_max_mps=speed_max, accel_ff_ne=accel_ff)

    def has_leg(self) -> bool:
        return self._leg is not None

    def hold_on_ground_or_position(self, dt_s: float) -> None:
        if self.landed:
            self._z_mode = "idle"
            self.roll_t = self.pitch_t = 0.0
            return
        self.fly_to_target(dt_s)
        self.climb_to(self.pos_target_ned[2], dt_s)

    # -- legs (straight lines at WPNAV speed) -------------------------------------------------
    def start_leg(self, end_ned) -> None:
        start = tuple(self.pos_target_ned)
        self._leg = (start, tuple(end_ned))
        self._leg_s = 0.0
        self._leg_v = 0.0
        self._leg_a = 0.0
        if self.params["WP_YAW_BEHAVIOR"] == 1:
            dn, de = end_ned[0] - start[0], end_ned[1] - start[1]
            if math.hypot(dn, de) > 2.0:
                self.yaw_t = math.atan2(de, dn)

    def distance_to_leg_end(self) -> float:
        if self._leg is None:
            return 0.0
        end, p = self._leg[1], self.est.pos_ned_m
        return math.sqrt((end[0] - p[0]) ** 2 + (end[1] - p[1]) ** 2 + (end[2] - p[2]) ** 2)

    def nav_output(self) -> tuple[float, float, float, float, float, float]:
        out = super().nav_output()
        if self._leg is not None:
            out = (*out[:4], self.distance_to_leg_end(), out[5])
        return out

    def fly_leg(self, dt_s: float) -> bool:
        """Move the target along the current leg and fly to it; True once the target is at
        the end. Without a leg, hold the current target."""
        if self._leg is None:
            self.hold_on_ground_or_position(dt_s)
            return True
        (sn, se, sd), (en, ee, ed) = self._leg
        dn, de, dd = en - sn, ee - se, ed - sd
        length = math.sqrt(dn * dn + de * de + dd * dd)
        p = self.params
        if length < 1e-3:
            self.pos_target_ned = [en, ee, ed]
            self.fly_to_target(dt_s)
            self.climb_to(ed, dt_s)
            return True
        un, ue, ud = dn / length, de / length, dd / length
        speed = self.speed_override_mps or p["WPNAV_SPEED"] / 100.0
        # vertical component within the climb/descent limits
        vlim = (p["WPNAV_SPEED_UP"] if ud < 0 else p["WPNAV_SPEED_DN"]) / 100.0
        if abs(ud) > 1e-6:
            speed = min(speed, vlim / abs(ud))
        acc = p["WPNAV_ACCEL"] / 100.0
        jerk = p["WPNAV_JERK"]
        remaining = length - self._leg_s
        v, a = self._leg_v, self._leg_a
        # jerk-limited bang-bang profile: brake when the remaining distance is what a
        # jerk-limited stop from (v, a) needs, else accelerate towards the leg speed
        if remaining <= _stopping_distance(v, a, acc, jerk) + v * dt_s:
            a_want = -acc
        else:
            a_want = max(-acc, min(acc, (speed - v) * LEG_SPEED_GAIN))
        # the target may not run more than a few metres ahead of the vehicle
        if self.distance_from_target() > 4.0 and a_want > 0.0:
            a_want = min(a_want, 0.0)
        a = min(a_want, a + jerk * dt_s) if a_want > a else max(a_want, a - jerk * dt_s)
        v += a * dt_s
        if v <= 0.0:
            # stopped: creep the rest of the way at the final-approach speed
            v, a = (min(0.5, remaining / max(dt_s, 1e-6)) if remaining > 1e-3 else 0.0), 0.0
        v = min(v, speed)
        self._leg_s = s = min(length, self._leg_s + v * dt_s)
        if s >= length:
            v = a = 0.0
        self._leg_v, self._leg_a = v, a
        self.pos_target_ned = [sn + un * s, se + ue * s, sd + ud * s]
        self.fly_to_target(dt_s, vel_ff=(un * v, ue * v), accel_ff=(un * a, ue * a))
        self.climb_to(self.pos_target_ned[2], dt_s, vel_ff_d=ud * v)
        return s >= length

    def distance_from_target(self) -> float:
        p, t = self.est.pos_ned_m, self.pos_target_ned
        return math.sqrt((t[0] - p[0]) ** 2 + (t[1] - p[1]) ** 2 + (t[2] - p[2]) ** 2)

    # -- takeoff and landing ------------------------------------------------------------------
    def takeoff_start(self, alt_m: float) -> None:
        self.hold_current_position()
        self._takeoff_alt_d = self.home_ned()[2] - alt_m
        self.landed = False
        self._landing = False
        self.pos.reset_z(self.params["MOT_SPIN_MIN"])
        self.say(INFO, f"Takeoff to {alt_m:.1f} m")

    def takeoff_run(self, dt_s: float) -> bool:
        """Climb towards the takeoff altitude; False once it is reached (or none is set)."""
        if self._takeoff_alt_d is None:
            return False
        target = self._takeoff_alt_d
        self.pos_target_ned[2] = max(target, self.pos_target_ned[2] - self._z_speed_limits()[0] * dt_s)
        self.fly_to_target(dt_s)
        self.climb_to(self.pos_target_ned[2], dt_s, vel_ff_d=-self._z_speed_limits()[0]
                      if self.pos_target_ned[2] > target else 0.0)
        if self.est.pos_ned_m[2] <= target + 0.3:
            self._takeoff_alt_d = None
            self.pos_target_ned[2] = target
            return False
        return True

    def land_start(self) -> None:
        self._landing = True
        self._leg = None
        p = self.est.pos_ned_m
        self.pos_target_ned[0], self.pos_target_ned[1] = p[0], p[1]
        self.say(INFO, "Landing")

    def land_run(self, dt_s: float) -> None:
        if self.landed:
            self._z_mode = "idle"
            return
        p = self.params
        alt = self.alt_above_home_m()
        high = (p["LAND_SPEED_HIGH"] or p["WPNAV_SPEED_DN"]) / 100.0
        rate = high if alt > p["LAND_ALT_LOW"] / 100.0 else p["LAND_SPEED"] / 100.0
        if self.est.position_ok:
            self.fly_to_target(dt_s)
        else:                                   # no position: land level, drifting with the wind
            self.roll_t = self.pitch_t = 0.0
        self._z_mode = "vel"
        self._vd_target = rate
        self._vel_ref[2] = rate
        # the height target descends at the landing rate and may run up to 2 m below the
        # vehicle: after touchdown that error drives a state-feedback law (LQR) to idle
        d = self.est.pos_ned_m[2]
        self.pos_target_ned[2] = min(max(self.pos_target_ned[2] + rate * dt_s, d - 0.5), d + 2.0)

    # -- the fast loop -----------------------------------------------------------------------
    def update(self, now_us: int) -> list[float]:
        """Run the mode (every NAV_DIVIDER calls), the cascade and the mixer; returns motor
        thrust fractions. Navigation (mode logic, position and velocity loops) runs at
        control rate / NAV_DIVIDER, as ArduCopter 3.x ran its position controller at 100 Hz;
        the vertical acceleration loop, attitude and rate loops and the mixer run every call."""
        self.now_us = now_us
        self.est = self.estimator.estimate()
        dt = self.dt
        if self.home is None and self.est.position_ok:
            self.home = self.position_geodetic()       # as ArduPilot: home at the first good fix
            self.say(INFO, "Home set at first position fix")
        if self._nav_count == 0:
            self._failsafes()
            self._z_mode = "idle"
            self.mode.run(self, dt * NAV_DIVIDER)
        self._nav_count = (self._nav_count + 1) % NAV_DIVIDER
        n = len(self.outputs)
        if not self.armed:
            self.outputs = [0.0] * n
            self.throttle_out = 0.0
            self._reset_controllers()
            return self.outputs
        if self.landed and self._z_mode in ("idle", "vel"):
            spin = self.params["MOT_SPIN_ARM"]
            self.outputs = [spin] * n
            self.throttle_out = 0.0
            self._reset_controllers()
            self._auto_disarm(dt)
            return self.outputs
        e = self.est
        if self._lqr_wanted():
            if self.law != "lqr":
                self._enter_lqr()
            out = self.lqr.update(e, self.pos_target_ned, self._vel_ref, self.yaw_t, self._acc_ref)
            spin_min = self.params["MOT_SPIN_MIN"]
            self.outputs = [max(v, spin_min) for v in out]
            self.throttle_out = sum(self.outputs) / len(self.outputs)
            self._land_detector(dt, saturated_low=bool(self.lqr.ctrl.saturated.all() and
                                                       max(self.outputs) <= spin_min + 1e-9))
            return self.outputs
        if self.law != "pid":
            self._enter_pid()
        lim = self.mixer.limits
        if self._z_mode == "throttle":
            thr = self._throttle_cmd
            self.pos.reset_z(thr)
        else:
            tilt = math.cos(e.euler_rad[0]) * math.cos(e.euler_rad[1])
            thr = self.pos.update_z_vel(e.vel_ned_mps[2], e.accel_ned_mps2[2], self._vd_target, tilt, dt,
                                        lim.throttle_lower, lim.throttle_upper)
        self.att.angle_to_rate(e.q_ned_frd, self.roll_t, self.pitch_t, self.yaw_t, self.yaw_rate_ff)
        roll, pitch, yaw = self.att.rate_to_torque(e.rates_frd_rads, dt, lim.roll_pitch, lim.yaw)
        out = self.mixer.mix(thr, roll, pitch, yaw)
        spin_min = self.params["MOT_SPIN_MIN"]
        self.outputs = [max(v, spin_min) for v in out]
        self.throttle_out = thr
        self._land_detector(dt)
        return self.outputs

    # -- control-law selection ----------------------------------------------------------------
    def _lqr_wanted(self) -> bool:
        """LQR flies the position-controlled modes when CTRL_TYPE = 1; pilot-throttle
        flight (STABILIZE) and flight without a position stay on the PID cascade."""
        return (self.lqr is not None and self.params["CTRL_TYPE"] == 1 and self._z_mode == "vel"
                and self.est.position_ok and not self.landed)

    def _on_ctrl_type(self, name: str, value: float) -> None:
        if value == 1 and self.lqr is None:
            raise ParamError("CTRL_TYPE 1 (LQR) is not available: no LQR design for this vehicle")
        self.say(NOTICE, "Control law: LQR" if value == 1 else "Control law: PID cascade")

    def _on_lqr_param(self, name: str, value: float) -> None:
        if self.lqr is None or self._lqr_bulk:
            return
        if name == "LQR_PRESET":
            self.apply_lqr_preset(int(value))
            return
        self.redesign_lqr()

    def lqr_weights(self) -> tuple[list[float], list[float]]:
        return [self.params[n] for n in LQR_Q_NAMES], [self.params[n] for n in LQR_R_NAMES]

    def redesign_lqr(self) -> None:
        """Redesign from the LQR_Q_*/LQR_R_* parameters; a refused design raises ParamError
        (the parameter store then restores the old value) and the old gains stay."""
        q, r = self.lqr_weights()
        try:
            d = self.lqr.redesign(q, r)
        except LqrDesignError as exc:
            raise ParamError(f"LQR design refused: {exc}") from None
        self.say(INFO, f"LQR redesigned, slowest pole |z| {max(abs(d.poles)):.4f}")

    def apply_lqr_preset(self, preset: int) -> None:
        if preset == 0:
            return
        q, r = LQR_PRESETS[preset]
        old = self.lqr_weights()
        self._lqr_bulk = True
        try:
            for n, v in zip(LQR_Q_NAMES + LQR_R_NAMES, list(q) + list(r)):
                self.params.set(n, v, save=False)
        finally:
            self._lqr_bulk = False
        try:
            self.redesign_lqr()
        except ParamError:
            self._lqr_bulk = True
            for n, v in zip(LQR_Q_NAMES + LQR_R_NAMES, old[0] + old[1]):
                self.params.set(n, v, save=False)
            self._lqr_bulk = False
            raise

    def _enter_lqr(self) -> None:
        """Bumpless PID -> LQR: the LQR integrators take over what the cascade was giving."""
        if self.law == "pid":
            self.lqr.seed(self.est, self.pos_target_ned, self._vel_ref, self.yaw_t, self.outputs, self._acc_ref)
        else:
            self.lqr.reset()
        self.law = "lqr"

    def _enter_pid(self) -> None:
        """Bumpless LQR -> PID: rate, vertical-acceleration and velocity integrators seeded
        from the motor outputs and lean the LQR left behind."""
        came_from, self.law = self.law, "pid"
        out = self.outputs
        if came_from != "lqr":
            return
        M = np.column_stack([np.ones(len(out)), ROLL_PITCH_SCALE * np.array(self.mixer.rf),
                             ROLL_PITCH_SCALE * np.array(self.mixer.pf), YAW_SCALE * np.array(self.mixer.yf)])
        thr, roll, pitch, yaw = np.linalg.lstsq(M, np.array(out), rcond=None)[0]
        for pid, v in zip(self.att.rate_pids, (roll, pitch, yaw)):
            pid.reset_filter()
            pid.set_integrator(float(v))
        e = self.est
        g = self.pos.gains
        tilt = math.cos(e.euler_rad[0]) * math.cos(e.euler_rad[1])
        # vertical: the acceleration PID's integrator takes the collective, less its P term
        a_t = g.vel_z_p * (self._vd_target - e.vel_ned_mps[2])
        self.pos.reset_z(float(thr) * tilt - g.accel_z.p * (-a_t + e.accel_ned_mps2[2]))
        # horizontal: the velocity PIDs' integrators take the acceleration of the present lean,
        # less the P term they will add for the present velocity error
        r, p, y = e.euler_rad
        a_fwd, a_right = -math.tan(p) * GRAVITY, math.tan(r) * GRAVITY / max(math.cos(p), 0.5)
        an = a_fwd * math.cos(y) - a_right * math.sin(y)
        ae = a_fwd * math.sin(y) + a_right * math.cos(y)
        t = self.pos_target_ned
        dn, de = t[0] - e.pos_ned_m[0], t[1] - e.pos_ned_m[1]
        dist = math.hypot(dn, de)
        v = sqrt_controller(dist, g.pos_xy_p, g.accel_xy_max_mps2) if dist > 1e-6 else 0.0
        vt = (self._vel_ref[0] + (v * dn / dist if dist > 1e-6 else 0.0),
              self._vel_ref[1] + (v * de / dist if dist > 1e-6 else 0.0))
        for pid, a, vti, vi in ((self.pos.vel_pid_n, an, vt[0], e.vel_ned_mps[0]),
                                (self.pos.vel_pid_e, ae, vt[1], e.vel_ned_mps[1])):
            pid.reset_filter()
            pid.set_integrator(a - g.vel_xy.p * (vti - vi))
        self.roll_t, self.pitch_t = r, p

    def _reset_controllers(self) -> None:
        self.law = "idle"
        if self.lqr is not None:
            self.lqr.reset()
        self.att.reset()
        self.pos.reset_xy()
        self.pos.reset_z()
        self.yaw_t = self.est.euler_rad[2]

    def _land_detector(self, dt_s: float, saturated_low: bool = False) -> None:
        e = self.est
        low = (saturated_low or (self.law == "pid" and self.mixer.limits.throttle_lower)
               or self.throttle_out < self.params["MOT_SPIN_MIN"] + 0.02)
        descending = self._landing or self._z_mode == "throttle" or self._vd_target > 0.0
        if low and descending and abs(e.vel_ned_mps[2]) < 1.0:
            self._land_timer += dt_s
        else:
            self._land_timer = 0.0
        if self._land_timer >= LAND_DETECT_S:
            self._land_timer = 0.0
            self.landed = True
            self._landed_timer = 0.0
            self.say(INFO, "Landed")
            if self.mode.number == md.AUTO:
                self.auto.on_landed(self)
            if self._landing:
                self._landing = False
                self.disarm(reason="landed")

    def _auto_disarm(self, dt_s: float) -> None:
        delay = self.params["DISARM_DELAY"]
        self._landed_timer += dt_s
        if delay > 0 and self._landed_timer >= delay:
            self.disarm(reason="auto disarm")

    def _failsafes(self) -> None:
        if self.failsafes.run(self) or not self.armed or self.landed:     # GCS, battery: failsafe.py
            return
        if self.mode.needs_position and not self.est.position_ok:
            self.say(CRITICAL, "EKF failsafe: lost position, LAND")
            self.mode = md.Land()
            self.mode.enter(self)
        elif self.mode.pilot_mode and not self.rc_fresh():
            self.say(CRITICAL, "Radio Failsafe: LAND")
            self.mode = md.Land()
            self.mode.enter(self)

    # -- state for telemetry ------------------------------------------------------------------
    @property
    def failsafe_active(self) -> bool:
        return self.armed and not self.landed and (not self.est.position_ok or
            (self.mode.pilot_mode and not self.rc_fresh()) or self.failsafes.active)

    @property
    def landed_state(self) -> int:
        """MAV_LANDED_STATE: 1 on ground, 2 in air, 3 taking off, 4 landing."""
        if self.landed:
            return ON_GROUND
        if self._takeoff_alt_d is not None:
            return TAKEOFF
        if self._landing:
            return LANDING
        return IN_AIR


def _stopping_distance(v: float, a: float, a_max: float, jerk: float) -> float:
    """Distance to stop from speed v and acceleration a with |accel| <= a_max and |jerk| <=
    jerk: ramp to -a_max, hold it, ramp back to zero (the classic S-curve stop)."""
    if v <= 0.0:
        return 0.0
    t1 = max(0.0, (a + a_max) / jerk)                 # a -> -a_max
    v1 = v + a * t1 - 0.5 * jerk * t1 * t1
    d1 = v * t1 + 0.5 * a * t1 * t1 - jerk * t1 ** 3 / 6.0
    v_tail = 0.5 * a_max * a_max / jerk              # speed shed while ramping -a_max -> 0
    if v1 <= v_tail:
        # no room to hold full deceleration: approximate the rest as a jerk-out from v1
        return max(0.0, d1) + max(v1, 0.0) * (a_max / jerk) * 2.0 / 3.0
    d2 = (v1 * v1 - v_tail * v_tail) / (2.0 * a_max)
    d3 = v_tail * (a_max / jerk) * 2.0 / 3.0
    return d1 + d2 + d3
