"""The 747 flight stack (ArduPlane modes) on the FlightStack base.

Arming and flight state: the model is airborne from the first tick (cruise at u0, the flight
condition's altitude) and cannot land, so the stack starts armed and flying; ARM is
acknowledged (already armed), DISARM is refused in the air, forced or not, and TAKEOFF and
LAND are refused. Altitude and airspeed are the flight condition's: a command or mission item
asking for another altitude or speed is refused with the reason. Modes set a yaw-rate demand
for the lateral law (autopilot/b747/control.py), except MANUAL, which passes the sticks to the
surfaces.
"""
from __future__ import annotations

import math
from dataclasses import replace

from autopilot import mission as mi
from autopilot.b747 import guidance
from autopilot.b747.control import LateralController
from autopilot.b747.estimator import B747Estimator
from autopilot.b747.params import CTRL_LQR, CTRL_PID, CTRL_PP
from autopilot.estimation import Estimate
from autopilot.frames import euler_to_quat, geodetic_to_ne, wrap_pi
from autopilot.hal import AirDataSample, AttitudeSample, GpsSample, ImuSample
from autopilot.params import ParamStore
from autopilot.failsafe import PlanePolicy
from autopilot.stack import ACCEPTED, DENIED, FAILED, IN_AIR, INFO, UNSUPPORTED, FlightStack, Mode, ModeRefused

ALT_TOL_M = 1.0            # a target within this of the held altitude is "the same altitude"
LAW_NAMES = {CTRL_PID: "pid", CTRL_LQR: "lqr", CTRL_PP: "pp"}


def _stick(pwm: int) -> float:
    """-1..1 from a PWM value, with ArduPilot's usual +-30 us dead zone."""
    d = pwm - 1500
    if abs(d) < 30:
        return 0.0
    return max(-1.0, min(1.0, d / 500.0))


class Manual(Mode):
    number, name, pilot_mode = 0, "MANUAL", True

    def run(self, s: B747Stack, dt: float) -> None:
        # roll stick right -> positive aileron (rolls right); right pedal -> negative rudder
        # (yaws right: B(3,2) < 0 in the seed's sign convention)
        s.manual_surfaces = (_stick(s.rc[0]) * s.u_max[0], -_stick(s.rc[3]) * s.u_max[1])


class Fbwa(Mode):
    """Roll hold: bank = roll stick x ROLL_LIMIT_DEG, wings level with the stick centred or no RC."""
    number, name = 5, "FBWA"

    def run(self, s: B747Stack, dt: float) -> None:
        stick = _stick(s.rc[0]) if s.rc_fresh() else 0.0
        phi = stick * math.radians(s.params["ROLL_LIMIT_DEG"])
        s.r_ref = s.ctl.rate_for_phi(phi)


class Cruise(Mode):
    """Heading hold on `yaw_t` (set at entry to the current heading; MAV_CMD_CONDITION_YAW or
    the roll stick, at 3 deg/s per full stick, move it)."""
    number, name = 7, "CRUISE"

    def enter(self, s: B747Stack) -> None:
        s.yaw_t = s.nav.heading_rad

    def run(self, s: B747Stack, dt: float) -> None:
        if s.rc_fresh():
            s.yaw_t = wrap_pi(s.yaw_t + _stick(s.rc[0]) * math.radians(3.0) * dt)
        s.r_ref = guidance.heading_hold(s.yaw_t, s.nav.heading_rad, s.heading_gain(), s.r_max())


class Loiter(Mode):
    """Circle (WP_LOITER_RAD, clockwise) around the position where the mode was entered."""
    number, name, needs_position = 12, "LOITER", True

    def enter(self, s: B747Stack) -> None:
        s.loiter_centre = s.nav.pos_ne_m

    def run(self, s: B747Stack, dt: float) -> None:
        s.fly_circle(s.loiter_centre)


class Rtl(Mode):
    """Fly home and circle there."""
    number, name, needs_position = 11, "RTL", True

    def run(self, s: B747Stack, dt: float) -> None:
        s.fly_circle(s.home_ne())


class Guided(Mode):
    """Fly to the guided target (DO_REPOSITION, SET_POSITION_TARGET_GLOBAL_INT) and circle it;
    with no target, circle where the mode was entered."""
    number, name, needs_position, guided_flag = 15, "GUIDED", True, True

    def enter(self, s: B747Stack) -> None:
        s.guided_target = s.nav.pos_ne_m

    def run(self, s: B747Stack, dt: float) -> None:
        s.fly_circle(s.guided_target)


class Auto(Mode):
    number, name, needs_position = 10, "AUTO", True

    def enter(self, s: B747Stack) -> None:
        if not any(it.command in NAV_ITEMS for it in s.mission_items[1:]):
            raise ModeRefused("Mode change failed: AUTO needs a mission with waypoints")
        s.auto.start(s)

    def run(self, s: B747Stack, dt: float) -> None:
        s.auto.run(s)


NAV_ITEMS = {mi.NAV_WAYPOINT, mi.NAV_LOITER_UNLIM, mi.NAV_RETURN_TO_LAUNCH}


class AutoMission:
    """Runs the stored mission: NAV_WAYPOINT legs by L1 (reached inside WP_RADIUS, or the
    item's own acceptance radius if larger, or past the finish line through the waypoint at
    right angles to the leg), NAV_LOITER_UNLIM circles its point, NAV_RETURN_TO_LAUNCH and the
    end of the mission switch to RTL ("Mission complete, changing mode to RTL", as ArduPlane)."""

    def __init__(self) -> None:
        self.started = False
        self.done = False
        self.prev: tuple[float, float] = (0.0, 0.0)
        self.loitering = False

    def start(self, s: B747Stack) -> None:
        self.started = True
        if self.done or s.mission_current < 1:
            s.set_mission_current(1)
        self.done = False
        self.begin(s, max(s.mission_current, 1))

    def begin(self, s: B747Stack, seq: int) -> None:
        self.prev = s.nav.pos_ne_m
        self.loitering = False
        s.set_mission_current(seq)
        self._skip_non_nav(s)

    def _skip_non_nav(self, s: B747Stack) -> None:
        while s.mission_current < len(s.mission_items):
            item = s.mission_items[s.mission_current]
            if item.command in NAV_ITEMS:
                return
            if item.command == mi.DO_SET_HOME:
                s.set_home_from_item(item)
            s.mission_item_reached(s.mission_current)
            s.set_mission_current(s.mission_current + 1)
        self._finish(s)

    def _finish(self, s: B747Stack) -> None:
        self.done = True
        s.say(INFO, "Mission complete, changing mode to RTL")
        s.set_role("RTL")

    def run(self, s: B747Stack) -> None:
        if self.done or s.mission_current >= len(s.mission_items):
            return
        item = s.mission_items[s.mission_current]
        target = s.item_ne(item)
        if item.command == mi.NAV_RETURN_TO_LAUNCH:
            s.mission_item_reached(s.mission_current)
            self.done = True
            s.set_role("RTL")
            return
        if item.command == mi.NAV_LOITER_UNLIM:
            s.pos_target_ned = [target[0], target[1], 0.0]
            s.fly_circle(target)
            return
        res = s.fly_leg(self.prev, target)
        dist = math.hypot(target[0] - s.nav.pos_ne_m[0], target[1] - s.nav.pos_ne_m[1])
        radius = max(s.params["WP_RADIUS"], item.param2)
        if dist < radius or res.along_m >= res.leg_m:
            s.mission_item_reached(s.mission_current)
            self.prev = target
            s.set_mission_current(s.mission_current + 1)
            self._skip_non_nav(s)


class B747Stack(FlightStack):
    """ArduPlane-numbered modes over the seed 003 lateral laws (module docstring)."""

    MODES = {c.number: c for c in (Manual, Fbwa, Cruise, Auto, Rtl, Loiter, Guided)}
    ROLES = {"AUTO": Auto.number, "GUIDED": Guided.number, "LOITER": Loiter.number, "RTL": Rtl.number}
    INITIAL_MODE = Cruise.number
    VEHICLE_NAME = "b747"
    FAILSAFE_POLICY = PlanePolicy

    def __init__(self, params: ParamStore, control_rate_hz: int, A, B, u_max, home_lat_deg: float,
                 home_lon_deg: float, alt_msl_m: float, u0_mps: float, heading_rad: float = 0.0) -> None:
        super().__init__(params, control_rate_hz)
        self.u_max = tuple(u_max)
        self.u0_mps = u0_mps
        self.alt_msl_m = alt_msl_m
        self.nav = B747Estimator(home_lat_deg, home_lon_deg, alt_msl_m)
        self.nav.heading_rad = heading_rad
        self.ctl = LateralController(params, A, B, u_max, self.dt)
        self.origin = (home_lat_deg, home_lon_deg, alt_msl_m)
        self.home = (home_lat_deg, home_lon_deg, alt_msl_m)
        self.armed = True                      # airborne from the start (module docstring)
        self.landed = False
        self.auto = AutoMission()
        self.r_ref = 0.0
        self.manual_surfaces = (0.0, 0.0)
        self.loiter_centre = (0.0, 0.0)
        self.guided_target = (0.0, 0.0)
        self.outputs = [0.0, 0.0]
        self.yaw_t = heading_rad
        self._law_kind = self.ctl.kind
        self._refresh_est()

    # -- sensor inputs ------------------------------------------------------------------------
    def feed_gyro(self, s: ImuSample) -> None:
        self.last_imu = s
        self.nav.on_gyro(s)

    def feed_attitude(self, s: AttitudeSample) -> None:
        self.nav.on_attitude(s)

    def feed_air(self, s: AirDataSample) -> None:
        self.nav.on_air(s)

    def feed_gps(self, s: GpsSample) -> None:
        self.last_gps = s
        self.nav.on_gps(s)

    # -- geometry and guidance helpers ------------------------------------------------------
    def heading_gain(self) -> float:
        return self.params["B7_HDG_GAIN" if self.ctl.kind == CTRL_PID else "B7_HDG_GAIN_SF"]

    def r_max(self) -> float:
        """The turn rate whose coordinated-turn bank is ROLL_LIMIT_DEG."""
        return math.radians(self.params["ROLL_LIMIT_DEG"]) / abs(self.ctl.trim.phi_per_r)

    def home_ne(self) -> tuple[float, float]:
        if self.home is None:
            return (0.0, 0.0)
        return geodetic_to_ne(self.origin[0], self.origin[1], self.home[0], self.home[1])

    def item_ne(self, item: mi.MissionItem) -> tuple[float, float]:
        if not item.has_position:
            return self.nav.pos_ne_m
        return geodetic_to_ne(self.origin[0], self.origin[1], item.lat_deg, item.lon_deg)

    def fly_circle(self, centre: tuple[float, float]) -> None:
        self.pos_target_ned = [centre[0], centre[1], 0.0]
        self.r_ref, _ = guidance.loiter(self.nav.pos_ne_m, self.nav.vel_ne_mps, centre, self.params["WP_LOITER_RAD"],
                                        True, self.heading_gain(), self.r_max())

    def fly_leg(self, a: tuple[float, float], b: tuple[float, float]) -> guidance.L1Result:
        self.pos_target_ned = [b[0], b[1], 0.0]
        g = guidance.L1Gains(self.params["NAVL1_PERIOD"], self.params["NAVL1_DAMPING"])
        res = guidance.l1_waypoint(g, self.nav.pos_ne_m, self.nav.vel_ne_mps, a, b, self.r_max())
        self.r_ref = res.r_ref
        return res

    # -- the control step ---------------------------------------------------------------------
    def _refresh_est(self) -> None:
        n = self.nav
        lat = n.lateral()
        pn, pe = n.pos_ne_m
        vn, ve = n.vel_ne_mps
        self.est = Estimate(self.now_us, euler_to_quat(lat.phi_rad, 0.0, n.heading_rad),
                            (lat.phi_rad, 0.0, n.heading_rad), (lat.p_rads, 0.0, lat.r_rads),
                            (pn, pe, 0.0), (vn, ve, 0.0), (0.0, 0.0, 0.0), self.origin,
                            n.attitude_ok, n.position_ok)

    def update(self, now_us: int) -> list[float]:
        self.now_us = now_us
        self.failsafes.run(self)                  # FS_GCS_ENABL / FS_LONG_ACTN: failsafe.py
        self.nav.tick(now_us)
        self._refresh_est()
        if not self.nav.attitude_ok:
            self.outputs = [0.0, 0.0]
            self.law = "idle"
            return self.outputs
        meas = self.nav.lateral()
        if self.ctl.kind != self._law_kind:
            self._law_kind = self.ctl.kind
            self.ctl.cascade.reset()
            self.say(INFO, f"Lateral law: {LAW_NAMES[self._law_kind]}")
        self.mode.run(self, self.dt)
        if self.mode.number == Manual.number:
            da, dr = self.manual_surfaces
            self.ctl.observe_only(meas, (da, dr))
            self.law = "manual"
        else:
            self.r_ref = guidance.clip(self.r_ref, self.r_max())
            da, dr = self.ctl.update(meas, self.r_ref, self.dt)
            self.law = LAW_NAMES[self.ctl.kind]
        self.roll_t = self.ctl.phi_for_rate(self.r_ref) if self.mode.number != Manual.number else meas.phi_rad
        if self.mode.number != Cruise.number:
            self.yaw_t = self.nav.course_rad if self.mode.number == Fbwa.number else self._bearing_to_target()
        self.outputs = [da / self.u_max[0], dr / self.u_max[1]]
        return self.outputs

    def _bearing_to_target(self) -> float:
        p, t = self.nav.pos_ne_m, self.pos_target_ned
        return math.atan2(t[1] - p[1], t[0] - p[0])

    def on_mode_changed(self, old: Mode, new: Mode) -> None:
        self.say(INFO, f"Mode {new.name}")
        if old.number == Manual.number:
            self.ctl.reset(self.nav.lateral())

    # -- arming, commands -----------------------------------------------------------------------
    def disarm(self, force: bool = False, reason: str = "") -> tuple[int, str | None]:
        return FAILED, "Disarm refused: the 747 is airborne and cannot land"

    def takeoff(self, alt_m: float) -> tuple[int, str | None]:
        return UNSUPPORTED, "Takeoff refused: the 747 starts airborne in cruise"

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        return DENIED, f"Change speed refused: airspeed is held at {self.u0_mps:g} m/s"

    def altitude_refusal(self, d_m: float) -> str | None:
        """A target at NED down d_m (from the origin at the held altitude) differs from it?"""
        if not math.isfinite(d_m):
            return "altitude is not finite"
        if abs(d_m) > ALT_TOL_M:
            return f"alt {self.alt_msl_m - d_m:.0f} m, held {self.alt_msl_m:.0f}"   # fits STATUSTEXT
        return None

    def guided_position(self, n: float, e: float, d: float, yaw: float | None = None,
                        vel_ff_ned=None) -> tuple[int, str | None]:
        if self.mode.number != Guided.number:
            return FAILED, "Guided target ignored: not in GUIDED"
        if not (math.isfinite(n) and math.isfinite(e)):
            return DENIED, "Guided: position is not finite"
        why = self.altitude_refusal(d)
        if why:
            return DENIED, f"Guided refused: {why}"
        if math.hypot(n - self.nav.pos_ne_m[0], e - self.nav.pos_ne_m[1]) > 100000.0:
            return DENIED, "Guided target: more than 100 km away"
        self.guided_target = (n, e)
        return ACCEPTED, None

    # -- mission ---------------------------------------------------------------------------------
    def validate_item(self, item: mi.MissionItem) -> None:
        if item.seq == 0:                       # home: its altitude is the field's, not a target
            mi.validate_item(mi.MissionItem(0, mi.NAV_WAYPOINT, mi.FRAME_GLOBAL_RELATIVE_ALT, lat_deg=item.lat_deg,
                                            lon_deg=item.lon_deg))
            return
        if item.command in (mi.NAV_TAKEOFF, mi.NAV_LAND):
            raise mi.MissionItemError(f"item {item.seq}: the 747 model cannot take off or land", mi.MISSION_UNSUPPORTED)
        if item.command in (mi.DO_CHANGE_SPEED, mi.DO_JUMP, mi.NAV_LOITER_TIME):
            raise mi.MissionItemError(f"item {item.seq}: command {item.command} not supported by the b747",
                                      mi.MISSION_UNSUPPORTED)
        if item.command in NAV_ITEMS and item.command != mi.NAV_RETURN_TO_LAUNCH:
            if item.frame in mi.ABSOLUTE_FRAMES:
                d = self.alt_msl_m - item.alt_m
            elif item.frame in mi.RELATIVE_FRAMES:
                d = -item.alt_m                  # home is at the held altitude
            else:
                d = 0.0                          # MAV_FRAME_MISSION: no altitude
            why = self.altitude_refusal(d) if math.isfinite(item.alt_m) else None
            if why:
                raise mi.MissionItemError(f"item {item.seq}: {why}", mi.MISSION_INVALID_PARAM7)
            mi.validate_item(replace(item, alt_m=0.0) if math.isfinite(item.alt_m) else item)
            return
        mi.validate_item(item)

    # -- telemetry ---------------------------------------------------------------------------------
    def airspeed_mps(self) -> float:
        return self.nav.airspeed_mps

    def servo_pwm(self) -> list[int]:
        """Aileron and rudder, -1..1 of travel as 1000..2000 us."""
        return [int(round(1500 + 500 * max(-1.0, min(1.0, o)))) for o in self.outputs]

    @property
    def landed_state(self) -> int:
        return IN_AIR
