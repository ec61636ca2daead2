"""The seed 000 airship's flight stack: Blimp mode numbers, the seed's PID pair or its LQR
(CTRL_TYPE), a speed and a rate-limited altitude reference, missions as altitude targets at
along-track positions. It sees sensor samples and GCS requests only, never truth.

The vehicle flies a fixed track (the home heading) in the vertical plane: it cannot turn, so
RTL and VELOCITY are refused with the reason, and a mission waypoint is projected onto the
track (refused when farther off it than WP_XTRACK_MAX or behind the previous one).

Outputs (`outputs`, 0..1 each, for SERVO_OUTPUT_RAW and the composition root): left motor,
right motor (thrust / OUT_THRUST_N), vectoring ((mu + 90) / 180), elevator ((de + 25) / 50)."""

from __future__ import annotations

import math
from collections.abc import Callable

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.control.lqr import LqrDesignError
from autopilot.control.pid import PidGains
from autopilot.failsafe import BlimpPolicy
from autopilot.hal import Vec3
from autopilot.params import ParamError, ParamStore
from autopilot.stack import (
    ACCEPTED,
    DENIED,
    FAILED,
    IN_AIR,
    LANDING,
    NOTICE,
    ON_GROUND,
    TAKEOFF,
    WARNING,
    EstimatorFeeds,
    FlightStack,
)
from autopilot.vehicles.airship import modes as am
from autopilot.vehicles.airship.estimation import TrackEstimator, TrackTrig, longitudinal_cs
from autopilot.vehicles.airship.guidance import AltitudeReference, KinematicShaper, Track, item_alt_above_home
from autopilot.vehicles.airship.laws import ActuatorLimits, LongState, LongTarget, SeedLqrLaw, SeedPidLaw, TrimPoint
from autopilot.vehicles.airship.mission import AirshipMission
from autopilot.vehicles.airship.params import LQR_PRESETS, LQR_Q_NAMES, LQR_R_NAMES

# the output stage's full scale (the airframe's servos and motors, plants/airship/seed.py)
OUT_THRUST_N = 12.0
OUT_MU_DEG = 90.0
OUT_ELEV_DEG = 25.0
LANDED_SPEED_MPS = 1.0

# (speed m/s) -> (TrimPoint, LinearModel with inputs thrust_n, mu_deg, elevator_deg); built by
# the composition root from the plant's own trim and linearisation
ModelFn = Callable[[float], tuple[TrimPoint, object]]


def outputs_to_commands(out: list[float]) -> tuple[float, float, float]:
    """(thrust per motor N, mu deg, elevator deg) from the four outputs (the mean motor)."""
    return (
        0.5 * (out[0] + out[1]) * OUT_THRUST_N,
        out[2] * 2 * OUT_MU_DEG - OUT_MU_DEG,
        out[3] * 2 * OUT_ELEV_DEG - OUT_ELEV_DEG,
    )


class AirshipStack(EstimatorFeeds, FlightStack):
    """One airship autopilot. Feed samples, call `update` at the control rate."""

    MODES = am.MODES
    ROLES = {"AUTO": am.AUTO, "GUIDED": am.LOITER, "LOITER": am.LOITER, "LAND": am.LAND}
    INITIAL_MODE = am.MANUAL
    VEHICLE_NAME = "airship"
    COMMANDS = mc.BLIMP  # the mission commands it flies (autopilot.mission_commands)
    FAILSAFE_POLICY = BlimpPolicy

    def __init__(
        self, params: ParamStore, estimator: TrackEstimator, control_rate_hz: int, track: Track, model_fn: ModelFn
    ) -> None:
        super().__init__(params, control_rate_hz)
        self.estimator = estimator
        self.track = track
        self._trig = TrackTrig(track.heading_rad)
        self.model_fn = model_fn
        self.auto = mi.MissionEngine(self, AirshipMission(self))
        self.outputs = [0.0, 0.0, (0.0 + OUT_MU_DEG) / (2 * OUT_MU_DEG), 0.5]
        self.alt_ref = AltitudeReference(0.0)
        self.speed_target = params["ASHIP_SPEED"]
        self.speed_override: float | None = None
        self.long = LongState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.demand = "idle"  # "fly" (laws), "direct" (manual), "idle"
        self.direct = (0.0, 0.0)  # thrust N, elevator deg for "direct"
        self.command = (0.0, 0.0, 0.0)  # last thrust, mu, elevator
        self._validate_last_along: float | None = None
        self._build_laws(self.speed_target)
        params.subscribe("ALT_PID_", lambda n, v: self._set_pid_gains())
        params.subscribe("SPD_PID_", lambda n, v: self._set_pid_gains())
        params.subscribe("LQR_", self._on_lqr_param)
        params.subscribe("ASHIP_SPEED", self._on_speed)
        params.subscribe("ASHIP_THR_MAX", lambda n, v: self._build_laws(self.cruise_speed()))
        params.subscribe("ASHIP_ELEV_MAX", lambda n, v: self._build_laws(self.cruise_speed()))
        params.subscribe("CTRL_TYPE", lambda n, v: self._reset_laws())
        params.subscribe("ASHIP_ALT_", lambda n, v: self._set_alt_shaper())

    def _set_alt_shaper(self) -> None:
        """Streamed LOITER altitude targets are shaped (acceleration and jerk limited, as
        ArduPilot's position controller shapes its targets) unless ASHIP_ALT_ACC is 0. Under
        the LQR with LQR_REF_FF the jerk is also held within what its thrust can pitch
        (climb_ff.py). Limits change in place: a stream being shaped goes on from where it is."""
        p = self.params
        acc, jerk = p["ASHIP_ALT_ACC"], p["ASHIP_ALT_JERK"]
        self.lqr.ref_ff = p["LQR_REF_FF"] == 1
        if p["CTRL_TYPE"] == 1 and self.lqr.ref_ff:
            jerk = min(jerk, self.lqr.shaped_jerk_max())
        sh = self.alt_ref.shaper
        if acc <= 0.0:
            self.alt_ref.shaper = None
        elif sh is None:
            self.alt_ref.shaper = KinematicShaper(acc, jerk, leash_m=p["ASHIP_ALT_LEASH"])
        else:
            sh.accel_max, sh.jerk_max, sh.leash_m = acc, jerk, p["ASHIP_ALT_LEASH"]
        self.alt_ref.ff_gain = p["ASHIP_ALT_FF"]

    # -- laws ----------------------------------------------------------------------------------
    def _limits(self) -> ActuatorLimits:
        p = self.params
        return ActuatorLimits(0.0, p["ASHIP_THR_MAX"], p["ASHIP_ELEV_MAX"])

    def _pid_gains(self) -> tuple[PidGains, PidGains]:
        return (
            PidGains.from_params(self.params.group("ALT_PID_")),
            PidGains.from_params(self.params.group("SPD_PID_")),
        )

    def _set_pid_gains(self) -> None:
        self.pid.set_gains(*self._pid_gains())

    def lqr_weights(self) -> tuple[list[float], list[float]]:
        return [self.params[n] for n in LQR_Q_NAMES], [self.params[n] for n in LQR_R_NAMES]

    def _build_laws(self, speed_mps: float) -> None:
        """Trim and linearise at the cruise speed (via the composition root), then the laws."""
        trim, sys = self.model_fn(speed_mps)
        q, r = self.lqr_weights()
        lqr = SeedLqrLaw(
            sys, trim, self._limits(), self.dt, q, r, int(self.params["LQR_XE_MODE"]), self.params["LQR_XE_MAX"]
        )  # raises LqrDesignError
        self.trim = trim
        self.sys = sys
        self.lqr = lqr
        alt, spd = self._pid_gains()
        self.pid = SeedPidLaw(trim, self._limits(), alt, spd)
        self._set_alt_shaper()  # the LQR's jerk limit depends on its trim and limits

    def _on_speed(self, name: str, v: float) -> None:
        try:
            self._build_laws(v)
        except Exception as exc:  # TrimError or LqrDesignError: refuse the value
            raise ParamError(f"ASHIP_SPEED {v:g}: no trim or LQR there ({exc})") from None
        if self.speed_override is None:
            self.speed_target = v

    def _on_lqr_param(self, name: str, value: float) -> None:
        if name == "LQR_REF_FF":
            self._set_alt_shaper()
            return
        if name in ("LQR_XE_MODE", "LQR_XE_MAX"):
            self.lqr.xe_mode = int(self.params["LQR_XE_MODE"])
            self.lqr.xe_err_max_m = self.params["LQR_XE_MAX"]
            self.lqr.reset()
            return
        if name == "LQR_PRESET":
            q, r = LQR_PRESETS[int(value)]
            for n, x in zip(LQR_Q_NAMES, q):
                self.params.set(n, x, save=False)
            for n, x in zip(LQR_R_NAMES, r):
                self.params.set(n, x, save=False)
            return
        q, r = self.lqr_weights()
        try:
            self.lqr.redesign(q, r)
        except LqrDesignError as exc:
            raise ParamError(f"{name}: LQR redesign refused ({exc})") from None

    def _reset_laws(self) -> None:
        self.pid.reset()
        self.lqr.reset()
        self._set_alt_shaper()  # the LQR's jerk limit

    @property
    def active_law(self):
        return self.lqr if self.params["CTRL_TYPE"] == 1 else self.pid

    # -- geometry ------------------------------------------------------------------------------
    def along_track_m(self) -> float:
        """Where the airship is along the track (m from the track origin)."""
        p = self.position_geodetic()
        return 0.0 if p is None else self.track.along_cross(p[0], p[1])[0]

    def home_alt_msl(self) -> float:
        if self.home is not None:
            return self.home[2]
        o = self.est.origin
        return o[2] if o is not None else 0.0

    def cruise_speed(self) -> float:
        return self.speed_override if self.speed_override is not None else self.params["ASHIP_SPEED"]

    # -- targets the modes set -----------------------------------------------------------------
    def fly(self, alt_rate_mps: float | None = None) -> None:
        """This step: the laws fly the speed target and the altitude reference."""
        self.demand = "fly"
        if alt_rate_mps is not None:
            self.alt_ref.rate = alt_rate_mps

    def hold_altitude_here(self) -> None:
        self.alt_ref.reset(max(0.0, self.long.h_m))

    def climb_to(self, alt_m: float, rate_mps: float) -> None:
        self.alt_ref.go(alt_m, rate_mps)

    # -- commands ------------------------------------------------------------------------------
    def check_alt(self, alt_m: float) -> str | None:
        if not math.isfinite(alt_m):
            return "alt not finite"
        if alt_m < 0.0:
            return f"alt {alt_m:.0f} m below home"
        if alt_m > self.params["ASHIP_ALT_MAX"]:
            return f"alt {alt_m:.0f} > ASHIP_ALT_MAX"
        return None

    def takeoff(self, alt_m: float) -> tuple[int, str | None]:
        """MAV_CMD_NAV_TAKEOFF in LOITER: climb at ASHIP_CLIMB to alt_m above home."""
        if not self.armed:
            return FAILED, "Takeoff: not armed"
        if self.mode.number != am.LOITER:
            return DENIED, "Takeoff: airship takes off in LOITER"
        why = self.check_alt(alt_m)
        if why:
            return DENIED, f"Takeoff: {why}"
        self.climb_to(alt_m, self.params["ASHIP_CLIMB"])
        return ACCEPTED, None

    def guided_position(
        self, n: float, e: float, d: float, yaw: float | None = None, vel_ff_ned: Vec3 | None = None
    ) -> tuple[int, str | None]:
        """A LOITER altitude target (SET_POSITION_TARGET_*): only the altitude is used; the
        horizontal part is ignored (the airship flies its speed along the track). Reached at
        no more than ASHIP_CLIMB_MAX m/s; a GCS streaming a ramp with a climb-rate
        feed-forward (as gcs_tools altitude-ramp) gets its ramp (guidance.AltitudeReference)."""
        if self.mode.number != am.LOITER:
            return DENIED, "Position target: airship takes them in LOITER"
        if not all(math.isfinite(v) for v in (n, e, d)):
            return DENIED, "Position target: not finite"
        alt = self.home_ned()[2] - d
        why = self.check_alt(alt)
        if why:
            return DENIED, f"Position target: {why}"
        vmax = self.params["ASHIP_CLIMB_MAX"]
        if vel_ff_ned is not None and math.isfinite(vel_ff_ned[2]):
            self.alt_ref.follow(alt, -vel_ff_ned[2], vmax)
        else:
            self.climb_to(alt, vmax)
        return ACCEPTED, None

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        """MAV_CMD_DO_CHANGE_SPEED: a new cruise speed within ASHIP_SPEED's range (the laws
        are re-trimmed and the LQR redesigned there); -1 or 0 returns to ASHIP_SPEED."""
        if not math.isfinite(speed_mps):
            return DENIED, "Change speed: not finite"
        spec = self.params.spec("ASHIP_SPEED")
        if speed_mps <= 0:
            self.speed_override = None
            speed_mps = self.params["ASHIP_SPEED"]
        elif not spec.min <= speed_mps <= spec.max:
            return DENIED, f"Change speed: {speed_mps:g} outside [{spec.min:g}, {spec.max:g}] m/s"
        else:
            self.speed_override = speed_mps
        try:
            self._build_laws(speed_mps)
        except Exception as exc:
            self.speed_override = None
            return FAILED, f"Change speed: no trim at {speed_mps:g} m/s ({exc})"[:50]
        self.speed_target = speed_mps
        return ACCEPTED, None

    # -- mission -------------------------------------------------------------------------------
    def validate_item(self, item: mi.MissionItem) -> None:
        """The shared checks, then the airship's: no DO_JUMP or RTL (the track never comes
        back), waypoints within WP_XTRACK_MAX of the track and not behind the previous one,
        altitudes within [0, ASHIP_ALT_MAX] above home. Items arrive in order (seq 1 first)."""
        mi.validate_item(item)
        if item.seq <= 1:
            self._validate_last_along = None
        if item.command in (mi.DO_JUMP, mi.NAV_RETURN_TO_LAUNCH):
            what = "DO_JUMP" if item.command == mi.DO_JUMP else "RTL"
            raise mi.MissionItemError(f"item {item.seq}: {what} needs a turn", mi.MISSION_UNSUPPORTED)
        if item.command == mi.DO_CHANGE_SPEED:
            spec = self.params.spec("ASHIP_SPEED")
            if not (item.param2 <= 0 or spec.min <= item.param2 <= spec.max):
                raise mi.MissionItemError(
                    f"item {item.seq}: speed {item.param2:g} out of range", mi.MISSION_INVALID_PARAM2
                )
        if item.command in (mi.NAV_WAYPOINT, mi.NAV_TAKEOFF, mi.NAV_LOITER_TIME, mi.NAV_LOITER_UNLIM):
            if item.command == mi.NAV_WAYPOINT and not item.has_position:
                raise mi.MissionItemError(f"item {item.seq}: waypoint has no position", mi.MISSION_INVALID_PARAM5_X)
            alt = item_alt_above_home(item, self.home_alt_msl())
            why = self.check_alt(alt)
            if why and not (item.command != mi.NAV_TAKEOFF and not item.has_position and item.alt_m == 0.0):
                raise mi.MissionItemError(f"item {item.seq}: {why}", mi.MISSION_INVALID_PARAM7)
        if item.has_position and item.command in (
            mi.NAV_WAYPOINT,
            mi.NAV_LAND,
            mi.NAV_LOITER_TIME,
            mi.NAV_LOITER_UNLIM,
        ):
            along, cross = self.track.along_cross(item.lat_deg, item.lon_deg)
            if abs(cross) > self.params["WP_XTRACK_MAX"]:
                raise mi.MissionItemError(
                    f"item {item.seq}: {abs(cross):.0f} m off the track", mi.MISSION_INVALID_PARAM5_X
                )
            last = self._validate_last_along
            if last is not None and along < last - self.params["WP_RADIUS"]:
                raise mi.MissionItemError(
                    f"item {item.seq}: behind {last:.0f} m, no turning", mi.MISSION_INVALID_PARAM5_X
                )
            self._validate_last_along = along

    # -- the control step ----------------------------------------------------------------------
    def update(self, now_us: int) -> list[float]:
        self.now_us = now_us
        self.est = self.estimator.estimate()
        tr = self._trig = self._trig.of(self.track.heading_rad)
        self.long = longitudinal_cs(self.est, tr.c, tr.s, self.home_ned()[2])
        self._failsafes()
        self.housekeeping(now_us)  # servo/relay repeats, the fence check
        self.demand = "idle"
        if self.armed:
            self.mode.run(self, self.dt)
        self._update_landed()
        p = self.params
        mu = p["VEC_ANGLE"] if p["VEC_MODE"] == 1 else self.trim.mu_deg
        if not self.armed or self.demand == "idle":
            cmd = (0.0, mu, self.trim.elevator_deg if self.armed else 0.0)
            self.law = "idle"
        elif self.demand == "direct":
            cmd = (self.direct[0], mu, self.direct[1])
            self.law = "manual"
        else:
            h_ref = self.alt_ref.step(self.dt, self.long.h_m)
            law = self.active_law
            tgt = LongTarget(self.speed_target, h_ref, self.alt_ref.climb_rate, self.alt_ref.shaped)
            c = law.update(self.long, tgt, mu, self.dt)
            cmd = (c.thrust_n, c.mu_deg, c.elevator_deg)
            self.law = "lqr" if law is self.lqr else "pid"
        self.command = cmd
        self._set_outputs(cmd)
        return self.outputs

    def _set_outputs(self, cmd: tuple[float, float, float]) -> None:
        t, mu, de = cmd
        t = min(max(t / OUT_THRUST_N, 0.0), 1.0)
        mu_o = min(max((mu + OUT_MU_DEG) / (2 * OUT_MU_DEG), 0.0), 1.0)
        de_o = min(max((de + OUT_ELEV_DEG) / (2 * OUT_ELEV_DEG), 0.0), 1.0)
        self.outputs = [t, t, mu_o, de_o]
        self.throttle_out = t
        self.pitch_t = self.trim.x[2]
        self.yaw_t = self.track.heading_rad
        p = self.est.pos_ned_m
        self.pos_target_ned = [p[0], p[1], self.home_ned()[2] - self.alt_ref.value]

    def _update_landed(self) -> None:
        v = self.est.vel_ned_mps
        slow = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) < LANDED_SPEED_MPS
        low = self.long.h_m < self.params["LAND_ALT_LOW"] + 0.2
        self.landed = (not self.armed and low) or (low and slow)

    def _failsafes(self) -> None:
        self.failsafes.run(self)  # GCS and battery: failsafe.py (Blimp: LAND)
        if not self.armed or self.landed:
            return
        if not self.est.position_ok and self.mode.needs_position:
            self.say(WARNING, "Position lost: LAND")
            self.set_mode(am.LAND)

    # -- telemetry -----------------------------------------------------------------------------
    def on_armed(self) -> None:
        self._reset_laws()
        self.hold_altitude_here()
        self.speed_target = self.cruise_speed()

    def on_mode_changed(self, old, new) -> None:
        self.say(NOTICE, f"Mode {new.name}")

    @property
    def landed_state(self) -> int:
        if self.landed:
            return ON_GROUND
        if self.mode.number == am.LAND:
            return LANDING
        if self.alt_ref.target > self.long.h_m + 1.0 and self.long.h_m < 2.0:
            return TAKEOFF
        return IN_AIR

    def nav_output(self):
        roll, pitch, yaw, bearing, dist, _ = super().nav_output()
        return roll, pitch, yaw, math.degrees(self.track.heading_rad), dist, self.alt_ref.value - self.long.h_m
