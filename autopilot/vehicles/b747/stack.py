"""The 747 flight stack (ArduPlane modes) on the FlightStack base.

Arming and flight state: the model is airborne from the first tick (cruise at u0, the flight
condition's altitude) and cannot land, so the stack starts armed and flying; ARM is
acknowledged (already armed), DISARM is refused in the air, forced or not, and TAKEOFF and
LAND are refused. Altitude and airspeed are the flight condition's: a command or mission item
asking for another altitude or speed is refused with the reason. Modes set a yaw-rate demand
for the lateral law (autopilot/vehicles/b747/controller.py), except MANUAL, which passes the sticks to the
surfaces.
"""

from __future__ import annotations

import math
from dataclasses import replace

from autopilot import geofence as gf
from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.estimation import Estimate
from autopilot.failsafe import PlanePolicy
from autopilot.frames import geodetic_to_ne
from autopilot.hal import AirDataSample, AttitudeSample, GpsSample, ImuSample, Vec3
from autopilot.params import ParamStore
from autopilot.stack import ACCEPTED, DENIED, FAILED, IN_AIR, INFO, UNSUPPORTED, FlightStack, Mode
from autopilot.vehicles.b747 import guidance
from autopilot.vehicles.b747.controller import LateralController
from autopilot.vehicles.b747.estimation import B747Estimator
from autopilot.vehicles.b747.laws import LateralState
from autopilot.vehicles.b747.mission import B747Mission
from autopilot.vehicles.b747.modes import MODES, NAV_ITEMS, Auto, Cruise, Fbwa, Guided, Loiter, Manual, Rtl
from autopilot.vehicles.b747.params import CTRL_LQR, CTRL_PID, CTRL_PP

ALT_TOL_M = 1.0  # a target within this of the held altitude is "the same altitude"
LAW_NAMES = {CTRL_PID: "pid", CTRL_LQR: "lqr", CTRL_PP: "pp"}


def roll_yaw_quat(roll: float, yaw: float) -> tuple[float, float, float, float]:
    """frames.euler_to_quat(roll, 0.0, yaw) bit for bit, its products by cos(0) = 1 done (those
    by sin(0) = 0 kept: they decide the signs of zeros): four trigonometric calls, not six."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    sr0, cr0 = sr * 0.0, cr * 0.0
    return (cr * cy + sr0 * sy, sr * cy - cr0 * sy, cr0 * cy + sr * sy, cr * sy - sr0 * cy)


class B747Stack(FlightStack):
    """ArduPlane-numbered modes over the seed 003 lateral laws (module docstring)."""

    MODES = MODES
    ROLES = {"AUTO": Auto.number, "GUIDED": Guided.number, "LOITER": Loiter.number, "RTL": Rtl.number}
    INITIAL_MODE = Cruise.number
    VEHICLE_NAME = "b747"
    COMMANDS = mc.PLANE  # the mission commands it flies (autopilot.mission_commands)
    FAILSAFE_POLICY = PlanePolicy
    FENCE_RESPONSE = staticmethod(gf.plane_breach_response)  # ArduPlane's FENCE_ACTION

    def __init__(
        self,
        params: ParamStore,
        control_rate_hz: int,
        A,
        B,
        u_max,
        home_lat_deg: float,
        home_lon_deg: float,
        alt_msl_m: float,
        u0_mps: float,
        heading_rad: float = 0.0,
    ) -> None:
        super().__init__(params, control_rate_hz)
        self.u_max = tuple(u_max)
        self.u0_mps = u0_mps
        self.alt_msl_m = alt_msl_m
        self.nav = B747Estimator(home_lat_deg, home_lon_deg, alt_msl_m)
        self.nav.heading_rad = heading_rad
        self.ctl = LateralController(params, A, B, u_max, self.dt)
        self.origin = (home_lat_deg, home_lon_deg, alt_msl_m)
        self.home = (home_lat_deg, home_lon_deg, alt_msl_m)
        self.armed = True  # airborne from the start (module docstring)
        self.landed = False
        self.auto = mi.MissionEngine(self, B747Mission(self))
        self.r_ref = 0.0
        self.manual_surfaces = (0.0, 0.0)
        self.loiter_centre = (0.0, 0.0)
        self.guided_target = (0.0, 0.0)
        self.outputs = [0.0, 0.0]
        self.yaw_t = heading_rad
        self._law_kind = self.ctl.kind
        self._r_max = (None, None, 0.0)  # r_max's (limit, trim, value)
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
        """The turn rate whose coordinated-turn bank is ROLL_LIMIT_DEG (kept per limit and
        turn trim: it is asked for twice a tick)."""
        lim, trim = self.params["ROLL_LIMIT_DEG"], self.ctl.trim
        k = self._r_max
        if k[0] != lim or k[1] is not trim:
            k = self._r_max = (lim, trim, math.radians(lim) / abs(trim.phi_per_r))
        return k[2]

    def home_ne(self) -> tuple[float, float]:
        if self.home is None:
            return (0.0, 0.0)
        return geodetic_to_ne(self.origin[0], self.origin[1], self.home[0], self.home[1])

    def item_ne(self, item: mi.MissionItem) -> tuple[float, float]:
        if not item.has_position:
            return self.nav.pos_ne_m
        return geodetic_to_ne(self.origin[0], self.origin[1], item.lat_deg, item.lon_deg)

    def fly_circle(self, centre: tuple[float, float], radius_m: float = 0.0, clockwise: bool = True) -> float:
        """Circle `centre` (radius 0: WP_LOITER_RAD); returns the distance to the centre."""
        self.pos_target_ned = [centre[0], centre[1], 0.0]
        self.r_ref, d = guidance.loiter(
            self.nav.pos_ne_m,
            self.nav.vel_ne_mps,
            centre,
            radius_m or self.params["WP_LOITER_RAD"],
            clockwise,
            self.heading_gain(),
            self.r_max(),
        )
        return d

    def min_turn_radius_m(self) -> float:
        """The tightest circle at ROLL_LIMIT_DEG: V / r_max."""
        return self.u0_mps / self.r_max()

    def fly_leg(self, a: tuple[float, float], b: tuple[float, float]) -> guidance.L1Result:
        self.pos_target_ned = [b[0], b[1], 0.0]
        g = guidance.L1Gains(self.params["NAVL1_PERIOD"], self.params["NAVL1_DAMPING"])
        res = guidance.l1_waypoint(g, self.nav.pos_ne_m, self.nav.vel_ne_mps, a, b, self.r_max())
        self.r_ref = res.r_ref
        return res

    # -- the control step ---------------------------------------------------------------------
    def _refresh_est(self) -> LateralState:
        """The Estimate from the navigation state; returns the lateral state it was built on."""
        n = self.nav
        lat = n.lateral()
        pn, pe = n.pos_ne_m
        vn, ve = n.vel_ne_mps
        self.est = Estimate(
            self.now_us,
            roll_yaw_quat(lat.phi_rad, n.heading_rad),
            (lat.phi_rad, 0.0, n.heading_rad),
            (lat.p_rads, 0.0, lat.r_rads),
            (pn, pe, 0.0),
            (vn, ve, 0.0),
            (0.0, 0.0, 0.0),
            self.origin,
            n.attitude_ok,
            n.position_ok,
        )
        return lat

    def update(self, now_us: int) -> list[float]:
        self.now_us = now_us
        self.failsafes.run(self)  # FS_GCS_ENABL / FS_LONG_ACTN: failsafe.py
        self.nav.tick(now_us)
        meas = self._refresh_est()  # the sensors' lateral state (nothing feeds them before the law)
        self.housekeeping(now_us)  # servo/relay repeats, the fence check
        if not self.nav.attitude_ok:
            self.outputs = [0.0, 0.0]
            self.law = "idle"
            return self.outputs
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

    def start_landing_sequence(self) -> tuple[int, str | None]:
        return UNSUPPORTED, "Land start refused: the 747 model is a cruise model and cannot land"

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        return DENIED, f"Change speed refused: airspeed is held at {self.u0_mps:g} m/s"

    def altitude_refusal(self, d_m: float) -> str | None:
        """A target at NED down d_m (from the origin at the held altitude) differs from it?"""
        if not math.isfinite(d_m):
            return "altitude is not finite"
        if abs(d_m) > ALT_TOL_M:
            return f"alt {self.alt_msl_m - d_m:.0f} m, held {self.alt_msl_m:.0f}"  # fits STATUSTEXT
        return None

    def guided_position(
        self, n: float, e: float, d: float, yaw: float | None = None, vel_ff_ned: Vec3 | None = None
    ) -> tuple[int, str | None]:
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
        if item.seq == 0:  # home: its altitude is the field's, not a target
            mi.validate_item(
                mi.MissionItem(
                    0, mi.NAV_WAYPOINT, mi.FRAME_GLOBAL_RELATIVE_ALT, lat_deg=item.lat_deg, lon_deg=item.lon_deg
                )
            )
            return
        if item.command in (mi.NAV_TAKEOFF, mi.NAV_LAND):
            raise mi.MissionItemError(f"item {item.seq}: the 747 model cannot take off or land", mi.MISSION_UNSUPPORTED)
        if item.command == mi.DO_CHANGE_SPEED:
            mi.validate_item(item)
            self.check_extra_item(item)
            return
        if item.command in NAV_ITEMS and item.command != mi.NAV_RETURN_TO_LAUNCH:
            if item.frame in mi.ABSOLUTE_FRAMES:
                d = self.alt_msl_m - item.alt_m
            elif item.frame in mi.RELATIVE_FRAMES:
                d = -item.alt_m  # home is at the held altitude
            else:
                d = 0.0  # MAV_FRAME_MISSION: no altitude
            why = self.altitude_refusal(d) if math.isfinite(item.alt_m) else None
            if why:
                raise mi.MissionItemError(f"item {item.seq}: {why}", mi.MISSION_INVALID_PARAM7)
            mi.validate_item(replace(item, alt_m=0.0) if math.isfinite(item.alt_m) else item)
            return
        mi.validate_item(item)

    def check_extra_item(self, item: mi.MissionItem) -> None:
        """What the 747 model adds to the command set's checks (mission_commands.PLANE): the
        held altitude for positioned NAV items, a loiter radius it can turn, and an airspeed
        change only to the one it flies."""
        c = item.command
        if c == mi.DO_CHANGE_SPEED:
            if item.param2 > 0 and abs(item.param2 - self.u0_mps) > 0.01:
                raise mi.MissionItemError(
                    f"item {item.seq}: speed {item.param2:g} m/s: the 747 model holds {self.u0_mps:g} m/s "
                    "(one linear model at its trim airspeed)",
                    mi.MISSION_INVALID_PARAM2,
                )
            return
        if c == mc.NAV_LOITER_TURNS and item.param3 != 0:
            r_min = self.min_turn_radius_m()
            if abs(item.param3) < r_min:
                raise mi.MissionItemError(
                    f"item {item.seq}: radius {abs(item.param3):g} m below the 747's {r_min:.0f} m turn "
                    f"at ROLL_LIMIT_DEG",
                    mi.MISSION_INVALID_PARAM3,
                )
        if c in (mc.NAV_LOITER_TURNS, mc.NAV_LOITER_TO_ALT) and math.isfinite(item.alt_m):
            if item.frame in mi.ABSOLUTE_FRAMES:
                d = self.alt_msl_m - item.alt_m
            elif item.frame in mi.RELATIVE_FRAMES:
                d = -item.alt_m
            else:
                d = 0.0
            why = self.altitude_refusal(d)
            if why:
                raise mi.MissionItemError(
                    f"item {item.seq}: {why} (the lateral model holds its altitude)", mi.MISSION_INVALID_PARAM7
                )

    # -- telemetry ---------------------------------------------------------------------------------
    def airspeed_mps(self) -> float:
        return self.nav.airspeed_mps

    def motor_pwm(self) -> list[int]:
        """Aileron and rudder, -1..1 of travel as 1000..2000 us (SERVO1, SERVO2; DO_SET_SERVO
        outputs follow them in SERVO_OUTPUT_RAW)."""
        return [int(round(1500 + 500 * max(-1.0, min(1.0, o)))) for o in self.outputs]

    @property
    def landed_state(self) -> int:
        return IN_AIR
