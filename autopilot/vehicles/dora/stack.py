"""DoraStack: the DORA airship's autopilot on the FlightStack base, with Blimp mode numbers.

Sensors in (what the seed models, §5): a GPS fix at 1 Hz (held between fixes), a compass
heading at 100 Hz, plus an altimeter for the altitude axis (ours). The observer configuration
(EST_TYPE 1-3) estimates (x, y, psi, u, v, r); CTRL_TYPE 1 holds a point with the LQR on that
estimate (the seed's law, designed for a hover), 0 with the PID cascade; waypoint legs and
approaches to a far hold point are flown by the cascade under either (the LQR is a local hover
law: it cannot turn DORA round to reach a point abeam). T3 holds the height. Nothing here reads
truth or imports the plant: the
composition root hands in `model_for(airspeed)`, the planar model's linearisation.

Modes (ArduPilot Blimp numbers) are in modes.py, the mission callbacks in mission.py."""

from __future__ import annotations

import math
from collections.abc import Callable

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.control.pid import PidGains
from autopilot.estimation import Estimate
from autopilot.failsafe import BlimpPolicy
from autopilot.frames import euler_to_quat, geodetic_to_ne, wrap_pi
from autopilot.hal import GpsSample, Vec3
from autopilot.params import ParamStore
from autopilot.stack import ACCEPTED, DENIED, FAILED, IN_AIR, INFO, ON_GROUND, WARNING, FlightStack, Mode
from autopilot.vehicles.dora.design import DesignError, DoraGains, design
from autopilot.vehicles.dora.estimation import DoraEstimator
from autopilot.vehicles.dora.laws import (
    AltitudeHold,
    CascadeGains,
    LqrLaw,
    PidCascade,
    Reference,
    Weathervane,
    clamp3,
)
from autopilot.vehicles.dora.mission import DoraMission
from autopilot.vehicles.dora.modes import AUTO, LAND, LOITER, MANUAL, MODES, RTL, VELOCITY  # noqa: F401

MAX_RANGE_M = 1000.0  # the GPS quantiser spans +-1024 m about home
MAX_ALT_M = 500.0
LANDED_ALT_M = 0.3


def yaw_quat(psi: float) -> tuple[float, float, float, float]:
    """frames.euler_to_quat(0.0, 0.0, psi) bit for bit, its products by cos(0) = 1 and
    sin(0) = 0 done: the same sums of the same terms, two trigonometric calls instead of six."""
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return (cy + 0.0 * sy, 0.0 * cy - 0.0 * sy, 0.0 * cy + 0.0 * sy, sy - 0.0 * cy)


class DoraStack(FlightStack):
    MODES = MODES
    ROLES = {"AUTO": AUTO, "GUIDED": LOITER, "LOITER": LOITER, "RTL": RTL, "LAND": LAND}
    INITIAL_MODE = MANUAL
    VEHICLE_NAME = "DORA airship"
    COMMANDS = mc.BLIMP  # the mission commands it flies (autopilot.mission_commands)
    FAILSAFE_POLICY = BlimpPolicy

    def __init__(
        self,
        params: ParamStore,
        control_rate_hz: int,
        model_for: Callable,
        thrust_limits_n: tuple[float, float],
        t3_max_n: float,
        arm_m: float,
    ) -> None:
        super().__init__(params, control_rate_hz)
        self.model_for = model_for
        self.t_min, self.t_max = thrust_limits_n
        self.t3_max = t3_max_n
        self.arm_m = arm_m
        self.auto = mi.MissionEngine(self, DoraMission(self))
        self.origin: tuple[float, float, float] | None = None
        self.gps_ne: tuple[float, float] | None = None
        self.psi_meas: float | None = None
        self.alt = AltitudeHold(t3_max_n)
        self.vane = Weathervane(params["DWV_TAU"])
        self.target = Reference(0.0, 0.0, 0.0)
        self.alt_target_m = 0.0
        self.climb_t: float | None = None
        self.leg_end: tuple[float, float] | None = None
        self.leg_bearing = 0.0
        self.speed_override = 0.0
        self.outputs = [0.0, 0.0, 0.0]
        self.thrust = (0.0, 0.0, 0.0)
        self.rtl_stage = ""
        self.approach = False
        self.d = None
        self.redesign()
        params.subscribe("D", self._on_param)
        params.subscribe("EST_TYPE", self._on_param)

    # -- design --------------------------------------------------------------------------
    def gains(self) -> DoraGains:
        p = self.params
        qv, qr, qd = p["DKF_Q_VEL"], p["DKF_Q_YAWR"], p["DKF_Q_DIST"]
        return DoraGains(
            q_lqr=tuple(p[n] for n in ("DLQ_Q_X", "DLQ_Q_Y", "DLQ_Q_PSI", "DLQ_Q_U", "DLQ_Q_V", "DLQ_Q_R")),
            r_lqr=p["DLQ_R"],
            obs_pole_rads=p["DOBS_POLE"],
            kf_q=(0.0, 0.0, 0.0, qv, qv, qr, qd, qd, qd / 10.0),
            kf_r=(p["DKF_R_GPS"], p["DKF_R_GPS"], p["DKF_R_PSI"]),
            kf_r_extra=p["DKF_R_NU"],
            dt=self.dt,
        )

    def redesign(self) -> None:
        """Gains from the parameters; raises DesignError (and keeps the old gains) on failure."""
        d = design(self.model_for(self.params["DLQ_AIRSPD"]), self.gains())
        self.d = d
        keep = self.estr.state() if getattr(self, "estr", None) is not None and self.estr.initialised else None
        self.estr = DoraEstimator(d, int(self.params["EST_TYPE"]))
        check = getattr(self, "check_observer", None)  # set by observer_kernel.use_compiled
        if check is not None:
            self.estr.fast = check(self.estr)
        if keep is not None:
            self.estr.reset(keep[0], keep[1], keep[2])
        self.lqr = LqrLaw(d.K, self.t_min, self.t_max, B_ff=d.B_ff if self.params["DLQ_FF"] else None)
        check = getattr(self, "check_lqr", None)  # set by observer_kernel.use_compiled
        self.fast_lqr = check(self) if check is not None else None
        p = self.params
        self.pid = PidCascade(
            CascadeGains(
                pos_p=p["DPID_POS_P"],
                speed=PidGains(p=p["DPID_SPD_P"], i=p["DPID_SPD_I"], imax=12.0),
                yaw_p=p["DPID_YAW_P"],
                yaw_rate=PidGains(p=p["DPID_RAT_P"], i=p["DPID_RAT_I"], imax=8.0),
            ),
            self.arm_m,
            self.t_min,
            self.t_max,
        )

    def _on_param(self, name: str, value: float) -> None:
        if name == "DWV_TAU":
            self.vane.tau_s = value
            return
        if not (name.startswith(("DLQ_", "DOBS_", "DKF_", "DPID_")) or name == "EST_TYPE"):
            return
        try:
            self.redesign()
            self.say(INFO, f"DORA gains redesigned ({name})")
        except DesignError as exc:
            self.say(WARNING, f"Design refused: {exc}"[:50])

    # -- sensors -------------------------------------------------------------------------
    def feed_gps(self, s: GpsSample) -> None:
        self.last_gps = s
        if s.fix_type < 3:
            return
        lat, lon = s.lat_e7 * 1e-7, s.lon_e7 * 1e-7
        if self.origin is None:
            self.origin = (lat, lon, s.alt_msl_mm * 1e-3)
        self.gps_ne = geodetic_to_ne(self.origin[0], self.origin[1], lat, lon)

    def feed_compass(self, psi_rad: float) -> None:
        if math.isfinite(psi_rad):
            self.psi_meas = psi_rad

    def feed_altimeter(self, h_m: float, dt_s: float) -> None:
        self.alt.measure(h_m, dt_s)

    # -- geometry helpers ------------------------------------------------------------------
    def height_m(self) -> float:
        """Height above the estimator origin (the boot point)."""
        return self.alt.h

    def item_ne(self, item: mi.MissionItem) -> tuple[float, float]:
        if not item.has_position or self.origin is None:
            p = self.est.pos_ned_m
            return p[0], p[1]
        return geodetic_to_ne(self.origin[0], self.origin[1], item.lat_deg, item.lon_deg)

    def item_height_m(self, item: mi.MissionItem) -> float:
        if item.frame in mi.ABSOLUTE_FRAMES and self.origin is not None:
            return item.alt_m - self.origin[2]
        return item.alt_m - self.home_ned()[2]

    # -- targets ---------------------------------------------------------------------------
    def hold_here(self) -> None:
        e = self.estr.state()
        self.leg_end = None
        self.vane.reset(e[2])
        self.target = Reference(e[0], e[1], e[2])
        self.alt_target_m = self.height_m() if not self.landed else 0.0

    def start_leg(self, n: float, e: float, height_m: float) -> None:
        s = self.estr.state()
        self.leg_end = (n, e)
        d = math.hypot(n - s[0], e - s[1])
        self.leg_bearing = math.atan2(e - s[1], n - s[0]) if d > 1.0 else s[2]
        self.target = Reference(s[0], s[1], self.leg_bearing)
        self.alt_target_m = height_m

    def leg_speed(self) -> float:
        return self.speed_override or self.params["WPNAV_SPEED"] / 100.0

    def fly_leg(self, dt_s: float) -> bool:
        """Move the carrot towards the leg end at WPNAV_SPEED; True once within WPNAV_RADIUS of
        it and the height is within a metre. At the end the heading weathervanes; more than 1.5
        radii away it points at the hold point instead (approach), back to hover within one."""
        t = self.target
        if self.leg_end is not None:
            n, e = self.leg_end
            dn, de = n - t.x_m, e - t.y_m
            rem = math.hypot(dn, de)
            step = self.leg_speed() * dt_s
            s = self.estr.state()
            lag = math.hypot(t.x_m - s[0], t.y_m - s[1])
            if rem <= step:
                self.target = Reference(n, e, t.psi_rad)
                self.leg_end = None
                self.vane.reset(t.psi_rad)
            elif lag < 10.0:  # do not run away from a ship that cannot keep up
                k = step / rem
                self.target = Reference(t.x_m + k * dn, t.y_m + k * de, self.leg_bearing, self.leg_speed())
            else:
                self.target = Reference(t.x_m, t.y_m, self.leg_bearing)
            return False
        s = self.estr.state()
        dist = math.hypot(t.x_m - s[0], t.y_m - s[1])
        radius = self.params["WPNAV_RADIUS"] / 100.0
        if dist > 1.5 * radius:
            self.approach = True
        elif dist < radius:
            self.approach = False
        if self.approach:
            # too far for the hover law (DORA cannot push sideways): point the nose at the
            # hold point (tail first would fly with the fins ahead, unstable on a real hull)
            brg = math.atan2(t.y_m - s[1], t.x_m - s[0])
            self.vane.reset(brg)
            psi = brg
        else:
            psi = self.vane.update(s[2], dt_s)
        self.target = Reference(t.x_m, t.y_m, psi)
        return dist <= radius and abs(self.height_m() - self.alt_target_m) < 1.0

    def distance_to_target(self) -> float:
        s = self.estr.state()
        end = self.leg_end or (self.target.x_m, self.target.y_m)
        return math.hypot(end[0] - s[0], end[1] - s[1])

    def rtl_start(self) -> None:
        h = max(self.params["RTL_ALT"] / 100.0 - self.home_ned()[2], self.height_m())
        g = self.geofencing
        hn = g.return_target().ne_m if g is not None and g.rally_items else self.home_ned()
        self.start_leg(hn[0], hn[1], h)
        self.rtl_stage = "return"

    def rtl_run(self, dt_s: float) -> None:
        if self.rtl_stage == "return":
            if self.fly_leg(dt_s):
                self.rtl_stage = "land"
                self.land_start()
        else:
            self.land_run(dt_s)

    def land_start(self) -> None:
        self.leg_end = None
        e = self.estr.state()
        self.target = Reference(e[0], e[1], e[2])
        self.vane.reset(e[2])
        self.climb_t = -self.params["LAND_SPEED"] / 100.0

    def land_run(self, dt_s: float) -> None:
        self.fly_leg(dt_s)
        self.climb_t = -self.params["LAND_SPEED"] / 100.0
        if self.landed and self.armed:
            self.climb_t = None
            self.alt_target_m = 0.0
            self.disarm(reason="landed")

    # -- commands --------------------------------------------------------------------------
    def takeoff(self, alt_m: float) -> tuple[int, str | None]:
        if not self.armed:
            return FAILED, "Takeoff: not armed"
        if not 0.5 <= alt_m <= MAX_ALT_M:
            return DENIED, f"Takeoff: altitude {alt_m:g} m outside 0.5..{MAX_ALT_M:g}"
        if self.mode.number != LOITER:
            return FAILED, "Takeoff: only in LOITER"
        self.alt_target_m = alt_m - self.home_ned()[2]
        return ACCEPTED, None

    def guided_position(
        self, n: float, e: float, d: float, yaw: float | None = None, vel_ff_ned: Vec3 | None = None
    ) -> tuple[int, str | None]:
        if self.mode.number != LOITER:
            return FAILED, "Position targets: only in LOITER"
        if not all(math.isfinite(v) for v in (n, e, d)):
            return DENIED, "Position target: not finite"
        hn = self.home_ned()
        if math.hypot(n - hn[0], e - hn[1]) > MAX_RANGE_M:
            return DENIED, f"Position target: beyond {MAX_RANGE_M:g} m of home"
        h = -d
        if not 0.0 <= h - (-hn[2]) <= MAX_ALT_M:
            return DENIED, "Position target: altitude out of range"
        self.start_leg(n, e, h)
        return ACCEPTED, None

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        if not 0.2 <= speed_mps <= 7.0:
            return DENIED, f"Change speed: {speed_mps:g} m/s outside 0.2..7"
        self.speed_override = speed_mps
        return ACCEPTED, None

    def validate_item(self, item: mi.MissionItem) -> None:
        super().validate_item(item)
        if item.command not in mi.NAV_COMMANDS or not item.has_position:
            return
        home = self.home or (self.position_geodetic() if self.origin else None)
        if home is not None:
            n, e = geodetic_to_ne(home[0], home[1], item.lat_deg, item.lon_deg)
            if math.hypot(n, e) > MAX_RANGE_M:
                raise mi.MissionItemError(
                    f"item {item.seq}: {math.hypot(n, e):.0f} m > {MAX_RANGE_M:g} m GPS span",
                    mi.MISSION_INVALID_PARAM5_X,
                )
        if item.frame in mi.RELATIVE_FRAMES and item.command != mi.NAV_LAND and not 0.0 <= item.alt_m <= MAX_ALT_M:
            raise mi.MissionItemError(
                f"item {item.seq}: altitude {item.alt_m:g} m outside 0..{MAX_ALT_M:g}", mi.MISSION_INVALID_PARAM7
            )

    # -- hooks -----------------------------------------------------------------------------
    def on_armed(self) -> None:
        self.pid.reset()
        if self.mode.number in (LOITER, AUTO):
            self.hold_here()
            if self.mode.number == AUTO:
                self.auto.start()

    def on_mode_changed(self, old: Mode, new: Mode) -> None:
        if new.number != LAND:
            self.climb_t = None

    def manual_outputs(self) -> None:
        if not self.rc_fresh():
            self._manual = (0.0, 0.0, 0.0)
            return
        k = self.params["PILOT_THR_MAX"] / 100.0
        fwd = (self.rc[1] - 1500) / 500.0 * -1.0  # stick forward = PWM low
        yaw = (self.rc[3] - 1500) / 500.0
        up = (self.rc[2] - 1500) / 500.0
        t1 = k * self.t_max * (fwd + yaw) / 2.0
        t2 = k * self.t_max * (fwd - yaw) / 2.0
        self._manual = (t1, t2, up * self.t3_max)

    # -- the control step ------------------------------------------------------------------
    def update(self, now_us: int) -> list[float]:
        self.now_us = now_us
        self.failsafes.run(self)  # GCS and battery: failsafe.py (Blimp: LAND)
        self.housekeeping(now_us)  # servo/relay repeats, the fence check
        if self.gps_ne is None or self.psi_meas is None:
            self._publish(None)
            self.outputs = [0.0, 0.0, 0.0]
            return self.outputs
        if not self.estr.initialised:
            self.estr.reset(self.gps_ne[0], self.gps_ne[1], self.psi_meas)
            self.hold_here()
        e = self.estr.state()
        self._manual = stepped = None
        self.mode.run(self, self.dt)
        t1 = t2 = t3 = 0.0
        if not self.armed:
            self.law = "idle"
        elif self._manual is not None:
            t1, t2, t3 = self._manual
            self.law = "manual"
        else:
            if self.landed and self.alt_target_m < LANDED_ALT_M and self.climb_t is None:
                self.law = "idle"
            elif int(self.params["CTRL_TYPE"]) == 1 and self.leg_end is None and not self.approach:
                # fast_lqr (compiled): the same thrusts, and the estimator stepped with them
                stepped = self.fast_lqr is not None and self.fast_lqr(self, e)
                t1, t2 = stepped or self.lqr.update(e, self.target, self.estr.disturbance)
                self.law = "lqr"
            else:
                if self.law != "pid":
                    self.pid.reset()
                t1, t2 = self.pid.update(e, self.target, self.dt)
                self.law = "pid"
            if self.law != "idle":
                t3 = self.alt.update(self.alt_target_m, self.dt, self.climb_t)
        t1, t2, t3 = clamp3(t1, t2, t3, self.t_min, self.t_max, self.t3_max)
        if not stepped:
            self.estr.update(self.gps_ne, self.psi_meas, (t1, t2), self.target.psi_rad)
        self.thrust = (t1, t2, t3)
        self._update_landed()
        self._publish(self.estr.state())
        self.outputs = [t1 / self.t_max, t2 / self.t_max, t3 / self.t3_max]
        self.throttle_out = (abs(t1) + abs(t2)) / (2.0 * self.t_max)
        self.yaw_t = self.target.psi_rad
        self.pos_target_ned = [self.target.x_m, self.target.y_m, -self.alt_target_m]
        return self.outputs

    def _update_landed(self) -> None:
        low = self.alt.h < LANDED_ALT_M
        if self.landed:
            if self.armed and self.alt.h > 2 * LANDED_ALT_M:
                self.landed = False
        elif low and self.alt.w <= 0.05 and (self.climb_t is not None or self.alt_target_m < LANDED_ALT_M):
            self.landed = True

    def _publish(self, s) -> None:
        if s is None:
            psi = self.psi_meas if self.psi_meas is not None else 0.0
            self.est = Estimate(
                self.now_us,
                euler_to_quat(0.0, 0.0, psi),
                (0.0, 0.0, psi),
                (0.0, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                self.origin,
                self.psi_meas is not None,
                False,
            )
            return
        x, y, psi, u, v, r = s
        c, sn = math.cos(psi), math.sin(psi)
        self.est = Estimate(
            self.now_us,
            yaw_quat(psi),
            (0.0, 0.0, wrap_pi(psi)),
            (0.0, 0.0, r),
            (x, y, -self.alt.h),
            (u * c - v * sn, u * sn + v * c, -self.alt.w),
            (0.0, 0.0, 0.0),
            self.origin,
            True,
            True,
        )

    # -- telemetry -------------------------------------------------------------------------
    def motor_pwm(self) -> list[int]:
        """Reversible thrusters: 1500 us is zero thrust, 1000/2000 us full reverse/forward
        (DO_SET_SERVO outputs follow them in SERVO_OUTPUT_RAW)."""
        return [int(round(1500 + 500 * min(max(o, -1.0), 1.0))) for o in self.outputs]

    def nav_output(self):
        roll, pitch, nav_b, tgt_b, dist, alt_err = super().nav_output()
        return roll, pitch, math.degrees(self.target.psi_rad), tgt_b, self.distance_to_target(), alt_err

    @property
    def landed_state(self) -> int:
        return ON_GROUND if self.landed else IN_AIR
