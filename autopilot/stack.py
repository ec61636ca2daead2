"""FlightStack: what every vehicle's autopilot shares and what the MAVLink services talk to.

A vehicle subclasses it with its own mode table, estimator and controllers. The base keeps
the GCS-facing state (events for STATUSTEXT, arming, mode changes with refusals, the stored
mission, home, RC override, battery) and answers the commands a vehicle cannot fly with a
clear refusal. Command methods return (MAV_RESULT, text): the command service sends the
result in COMMAND_ACK and the text (if any) as a STATUSTEXT."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.estimation import Estimate
from autopilot.failsafe import CopterPolicy, Failsafes, subscribe_checks
from autopilot.fence_rally import Geofencing
from autopilot.frames import geodetic_to_ne, ned_to_geodetic
from autopilot.hal import BaroSample, BatterySample, GpsSample, ImuSample, MagSample, Vec3
from autopilot.params import ParamStore
from autopilot.servo_relay import ServoRelay
from autopilot.stack_params import gcs_params, identity_params  # noqa: F401 (part of the stack's API)

# MAV_RESULT
ACCEPTED, DENIED, UNSUPPORTED, FAILED = 0, 2, 3, 4
# MAV_SEVERITY
EMERGENCY, ALERT, CRITICAL, ERROR, WARNING, NOTICE, INFO, DEBUG = range(8)
# MAV_LANDED_STATE
ON_GROUND, IN_AIR, TAKEOFF, LANDING = 1, 2, 3, 4
# mode roles the MAVLink services may ask for (MAV_CMD_NAV_LAND -> "LAND", and so on)
ROLE_NAMES = ("AUTO", "GUIDED", "LOITER", "RTL", "LAND")


@dataclass(frozen=True)
class Event:
    """Something the GCS should hear about: STATUSTEXT, MISSION_ITEM_REACHED, MISSION_CURRENT."""

    kind: str
    severity: int = INFO
    text: str = ""
    seq: int = -1


class ModeRefused(Exception):
    """Entering a mode is not possible now; the message is sent to the GCS."""


# MAV_SYS_STATUS_SENSOR controller bits (MAVLink common.xml), without importing pymavlink here
CTRL_RATE, CTRL_ATTITUDE, CTRL_YAW = 0x400, 0x800, 0x1000
CTRL_Z, CTRL_XY = 0x2000, 0x4000
CTRL_ALL = CTRL_RATE | CTRL_ATTITUDE | CTRL_YAW | CTRL_Z | CTRL_XY


def mode_control_bits(mode) -> int:
    """The SYS_STATUS controller bits a mode enables (ArduCopter's rule unless it says)."""
    bits = getattr(mode, "control_bits", None)
    if bits is not None:
        return bits
    base = CTRL_RATE | CTRL_ATTITUDE | CTRL_YAW
    return base | (CTRL_Z | CTRL_XY if mode.needs_position else 0)


class Mode:
    """One flight mode: `enter` may refuse, `run` sets the stack's targets each nav step."""

    number = -1
    name = "?"
    needs_position = False
    pilot_mode = False  # flies on RC sticks
    armable = True
    guided_flag = False  # MAV_MODE_FLAG_GUIDED_ENABLED in HEARTBEAT.base_mode
    # SYS_STATUS controllers enabled in this mode (CTRL_* bits below); None: rate, attitude
    # and yaw, plus altitude and horizontal position when the mode needs a position
    control_bits: int | None = None

    def enter(self, stack) -> None:
        """Raise ModeRefused to stay in the old mode."""

    def run(self, stack, dt_s: float) -> None:
        raise NotImplementedError


class EstimatorFeeds:
    """feed_imu/gps/baro/mag for a stack that flies on the shared `estimation.Estimator`
    (kept as `self.estimator`): each keeps the latest sample for telemetry and forwards it."""

    def feed_imu(self, s: ImuSample) -> None:
        self.last_imu = s
        self.estimator.imu(s)

    def feed_gps(self, s: GpsSample) -> None:
        self.last_gps = s
        self.estimator.gps(s)

    def feed_baro(self, s: BaroSample) -> None:
        self.last_baro = s
        self.estimator.baro(s)

    def feed_mag(self, s: MagSample) -> None:
        self.last_mag = s
        self.estimator.mag(s)


def blank_estimate() -> Estimate:
    """An estimate with nothing known yet (no attitude, no position)."""
    z = (0.0, 0.0, 0.0)
    return Estimate(0, (1.0, 0.0, 0.0, 0.0), z, z, z, z, z, None, False, False)


class FlightStack:
    """Base of every vehicle's autopilot. Subclasses set MODES (number -> Mode class),
    ROLES (role name -> mode number; a missing role is refused), INITIAL_MODE and
    VEHICLE_NAME, keep `est` current, and implement `update(now_us)`."""

    MODES: dict[int, type[Mode]] = {}
    ROLES: dict[str, int] = {}
    INITIAL_MODE = 0
    VEHICLE_NAME = "vehicle"
    FAILSAFE_POLICY = CopterPolicy  # failsafe.py: CopterPolicy, BlimpPolicy, PlanePolicy

    def __init__(self, params: ParamStore, control_rate_hz: int) -> None:
        self.params = params
        self.failsafes = Failsafes(self.FAILSAFE_POLICY())
        subscribe_checks(params, self.failsafes.policy)
        self.dt = 1.0 / control_rate_hz
        self.now_us = 0
        self.est: Estimate = blank_estimate()
        self.events: deque[Event] = deque(maxlen=200)
        self.armed = False
        self.landed = True
        self.home: tuple[float, float, float] | None = None
        self.mode: Mode = self.MODES[self.INITIAL_MODE]()
        self.auto: mi.MissionEngine | None = None  # the mission engine, with the vehicle's MissionCommands
        self.mission_items: list[mi.MissionItem] = []
        self.mission_current = 0
        self.outputs: list[float] = []
        self.throttle_out = 0.0
        self.law = "idle"  # the control law that produced the last outputs
        self.roll_t = self.pitch_t = self.yaw_t = 0.0
        self.pos_target_ned = [0.0, 0.0, 0.0]
        self.rc = [1500, 1500, 1000, 1500]
        self.rc_us: int | None = None
        self.gcs_lost = False
        self.last_gps: GpsSample | None = None
        self.last_imu: ImuSample | None = None
        self.last_baro: BaroSample | None = None
        self.last_mag: MagSample | None = None
        self.battery = BatterySample(0, 12.6, 0.0)
        self.consumed_mah = 0.0
        # fence and rally points (if the vehicle's table has the FENCE_/RALLY_ parameters),
        # servo and relay outputs of DO_SET_SERVO & co. on the channels the vehicle leaves free
        self.geofencing = Geofencing(self) if "FENCE_ENABLE" in params else None
        self.servo_relay = ServoRelay()

    # -- inputs ------------------------------------------------------------------------------
    def feed_battery(self, s: BatterySample, dt_s: float) -> None:
        self.battery = s
        self.consumed_mah += s.current_a * dt_s / 3.6

    def set_rc(self, channels: list[int], now_us: int) -> None:
        """RC_CHANNELS_OVERRIDE / MANUAL_CONTROL: PWM for roll, pitch, throttle, yaw."""
        for i, v in enumerate(channels[:4]):
            if 800 <= v <= 2200:
                self.rc[i] = int(v)
        self.rc_us = now_us

    def rc_fresh(self) -> bool:
        if self.rc_us is None:
            return False
        t = self.params["RC_OVERRIDE_TIME"]
        return t < 0 or (self.now_us - self.rc_us) <= t * 1e6

    # -- events ------------------------------------------------------------------------------
    def say(self, severity: int, text: str) -> None:
        self.events.append(Event("statustext", severity, text[:50]))

    def set_mission_current(self, seq: int) -> None:
        if seq != self.mission_current:
            self.mission_current = seq
            self.events.append(Event("mission_current", seq=seq))

    def mission_item_reached(self, seq: int) -> None:
        self.events.append(Event("mission_reached", seq=seq))
        self.say(INFO, f"Reached command #{seq}")

    # -- geometry ----------------------------------------------------------------------------
    def home_ned(self) -> tuple[float, float, float]:
        """Home in the estimator's NED frame (kept until home or the origin changes)."""
        o, h = self.est.origin, self.home
        if h is None or o is None:
            return (0.0, 0.0, 0.0)
        key = (o, tuple(h))
        cached = self.__dict__.get("_home_ned")
        if cached is None or cached[0] != key:
            n, e = geodetic_to_ne(o[0], o[1], h[0], h[1])
            cached = self._home_ned = (key, (n, e, o[2] - h[2]))
        return cached[1]

    def alt_above_home_m(self) -> float:
        return self.home_ned()[2] - self.est.pos_ned_m[2]

    def position_geodetic(self) -> tuple[float, float, float] | None:
        o = self.est.origin
        if o is None:
            return None
        p = self.est.pos_ned_m
        return ned_to_geodetic(o[0], o[1], o[2], p[0], p[1], p[2])

    # -- modes -------------------------------------------------------------------------------
    def role(self, name: str) -> int | None:
        """The mode number that plays `name` (AUTO, GUIDED, LOITER, RTL, LAND), or None."""
        return self.ROLES.get(name)

    def in_auto(self) -> bool:
        return self.mode.number == self.ROLES.get("AUTO")

    def set_role(self, name: str) -> tuple[int, str | None]:
        """Switch to the mode playing `name`; refused if this vehicle has none."""
        number = self.role(name)
        if number is None:
            return UNSUPPORTED, f"{self.VEHICLE_NAME} has no {name} mode"
        return self.set_mode(number)

    def set_mode(self, number: int) -> tuple[int, str | None]:
        cls = self.MODES.get(int(number))
        if cls is None:
            names = ", ".join(f"{c.number} {c.name}" for c in self.MODES.values())
            return UNSUPPORTED, f"Mode {number} not supported ({names})"
        if cls.number == self.mode.number:
            return ACCEPTED, None
        new = cls()
        if new.needs_position and not self.est.position_ok:
            return FAILED, f"Mode change failed: {new.name} requires position"
        if new.pilot_mode and not self.landed and not self.rc_fresh():
            return FAILED, f"Mode change failed: {new.name} requires RC"
        old = self.mode
        self.mode = new
        try:
            new.enter(self)
        except ModeRefused as exc:
            self.mode = old
            return FAILED, str(exc)
        self.on_mode_changed(old, new)
        return ACCEPTED, None

    def on_mode_changed(self, old: Mode, new: Mode) -> None:
        """Hook after a mode change has been accepted."""

    def mode_name(self) -> str:
        return self.mode.name

    # -- arming ------------------------------------------------------------------------------
    def prearm_failure(self) -> str | None:
        """The first reason arming must be refused, or None."""
        if not self.est.attitude_ok:
            return "PreArm: AHRS not healthy"
        if self.mode.needs_position or self.in_auto():
            if self.last_gps is None or self.last_gps.fix_type < 3:
                return "PreArm: Need 3D Fix"
            if not self.est.position_ok:
                return "PreArm: Need Position Estimate"
        if self.geofencing is not None:
            return self.geofencing.prearm_failure()
        return None

    def arm(self, force: bool = False) -> tuple[int, str | None]:
        if self.armed:
            return ACCEPTED, None
        if not self.mode.armable and not force:
            return FAILED, f"Arm: Mode {self.mode.name} not armable"
        if not force and self.params["ARMING_CHECK"] != 0:
            why = self.prearm_failure()
            if why:
                return FAILED, why
        self.armed = True
        if self.est.origin is not None and self.landed:
            self.home = self.position_geodetic()
        self.on_armed()
        self.say(INFO, "Arming motors")
        return ACCEPTED, None

    def on_armed(self) -> None:
        """Hook: reset controllers and targets for flight."""

    def disarm(self, force: bool = False, reason: str = "") -> tuple[int, str | None]:
        if not self.armed:
            return ACCEPTED, None
        if not self.landed and not force:
            return FAILED, "Disarm: vehicle is flying (use force)"
        self.armed = False
        if self.auto is not None:
            self.auto.started = False
        self.on_disarmed()
        self.say(INFO, "Disarming motors" + (f": {reason}" if reason else ""))
        return ACCEPTED, None

    def on_disarmed(self) -> None:
        """Hook after disarming."""

    # -- commands a vehicle may not support ----------------------------------------------------
    def takeoff(self, alt_m: float) -> tuple[int, str | None]:
        return UNSUPPORTED, f"Takeoff: not supported by the {self.VEHICLE_NAME}"

    def guided_position(
        self, n: float, e: float, d: float, yaw: float | None = None, vel_ff_ned: Vec3 | None = None
    ) -> tuple[int, str | None]:
        return UNSUPPORTED, f"Position targets: not supported by the {self.VEHICLE_NAME}"

    def guided_velocity_ned(self, vn: float, ve: float, vd: float) -> tuple[int, str | None]:
        return UNSUPPORTED, f"Velocity targets: not supported by the {self.VEHICLE_NAME}"

    def set_speed_override(self, speed_mps: float) -> tuple[int, str | None]:
        return UNSUPPORTED, f"Change speed: not supported by the {self.VEHICLE_NAME}"

    # -- home and mission ----------------------------------------------------------------------
    def set_home(self, lat: float, lon: float, alt: float) -> tuple[int, str | None]:
        if (
            not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt))
            or abs(lat) > 90
            or abs(lon) > 180
            or (lat == 0 and lon == 0)
        ):
            return DENIED, "Set home: invalid location"
        if self.est.origin is not None:
            n, e = geodetic_to_ne(self.est.origin[0], self.est.origin[1], lat, lon)
            if math.hypot(n, e) > 50000.0:
                return DENIED, "Set home: more than 50 km from origin"
        self.home = (lat, lon, alt)
        self.say(INFO, "Home set")
        return ACCEPTED, None

    def set_home_current(self) -> tuple[int, str | None]:
        p = self.position_geodetic()
        if p is None:
            return FAILED, "Set home: no position"
        self.home = p
        return ACCEPTED, None

    def set_home_from_item(self, item: mi.MissionItem) -> None:
        if item.param1 == 1 or not item.has_position:
            self.set_home_current()
        else:
            self.set_home(item.lat_deg, item.lon_deg, item.alt_m)

    def validate_item(self, item: mi.MissionItem) -> None:
        """Raise mission.MissionItemError for an item this vehicle cannot fly."""
        mi.validate_item(item)

    def set_mission(self, items: list[mi.MissionItem]) -> None:
        """Replace the stored mission (already validated). Item 0 is home."""
        self.mission_items = list(items)
        if self.mission_current >= len(items):
            self.mission_current = 0
        if self.auto is not None:
            self.auto.done = False

    def set_current_item(self, seq: int) -> tuple[int, str | None]:
        if not 0 <= seq < len(self.mission_items):
            return DENIED, f"Set current: no item {seq}"
        if self.in_auto() and self.auto is not None and self.auto.started:
            self.auto.begin(max(seq, 1))
        else:
            self.set_mission_current(seq)
        return ACCEPTED, None

    def mission_start(self) -> tuple[int, str | None]:
        if not self.mission_items[1:]:
            return FAILED, "Mission start: no mission"
        if not self.armed:
            return FAILED, "Mission start: vehicle not armed"
        if not self.in_auto():
            res, text = self.set_role("AUTO")
            if res != ACCEPTED:
                return res, text
        if self.auto.started and not self.auto.done:
            return ACCEPTED, None  # already flying it (entering AUTO in the air starts it)
        if self.mission_current < 1 or self.auto.done:
            self.set_mission_current(1)
        self.auto.start()
        return ACCEPTED, None

    # -- state for telemetry -------------------------------------------------------------------
    def nav_output(self) -> tuple[float, float, float, float, float, float]:
        """NAV_CONTROLLER_OUTPUT: (nav_roll_deg, nav_pitch_deg, nav_bearing_deg,
        target_bearing_deg, wp_dist_m, alt_error_m) from the position target."""
        p, t = self.est.pos_ned_m, self.pos_target_ned
        dn, de = t[0] - p[0], t[1] - p[1]
        dist = math.hypot(dn, de)
        bearing = math.degrees(math.atan2(de, dn)) if dist > 0.1 else 0.0
        return (
            math.degrees(self.roll_t),
            math.degrees(self.pitch_t),
            math.degrees(self.yaw_t),
            bearing,
            dist,
            p[2] - t[2],
        )

    def airspeed_mps(self) -> float:
        """VFR_HUD airspeed; the ground speed unless the vehicle knows better."""
        v = self.est.vel_ned_mps
        return math.hypot(v[0], v[1])

    def servo_pwm(self) -> list[int]:
        """SERVO_OUTPUT_RAW: outputs in [0, 1] as 1000..2000 us, then the channels set by
        DO_SET_SERVO / DO_SET_RELAY & co. (0 = not driven)."""
        out = self.motor_pwm()
        extra = self.servo_relay.outputs_us()
        if extra:
            out += [0] * (max(extra) - len(out))
            for ch, us in extra.items():
                if ch > len(self.outputs):
                    out[ch - 1] = us
        return out

    def motor_pwm(self) -> list[int]:
        return [int(round(1000 + 1000 * min(max(o, 0.0), 1.0))) for o in self.outputs]

    # -- servo, relay and fence commands (COMMAND_LONG and mission items) ----------------------
    def _servo_result(self, why: str | None) -> tuple[int, str | None]:
        return (FAILED, why) if why else (ACCEPTED, None)

    def do_set_servo(self, channel: int, pwm: int) -> tuple[int, str | None]:
        """MAV_CMD_DO_SET_SERVO; the vehicle's own actuator channels are refused."""
        self.servo_relay.reserved = set(range(1, len(self.outputs) + 1))
        return self._servo_result(self.servo_relay.set_servo(channel, pwm))

    def do_repeat_servo(self, channel: int, pwm: int, count: int, cycle_s: float) -> tuple[int, str | None]:
        self.servo_relay.reserved = set(range(1, len(self.outputs) + 1))
        return self._servo_result(self.servo_relay.repeat_servo(channel, pwm, count, cycle_s, self.now_us))

    def do_set_relay(self, relay: int, setting: int) -> tuple[int, str | None]:
        return self._servo_result(self.servo_relay.set_relay(relay, setting))

    def do_repeat_relay(self, relay: int, count: int, cycle_s: float) -> tuple[int, str | None]:
        return self._servo_result(self.servo_relay.repeat_relay(relay, count, cycle_s, self.now_us))

    def fence_enable(self, p1: int) -> tuple[int, str | None]:
        """MAV_CMD_DO_FENCE_ENABLE: 0 disable, 1 enable, 2 disable the floor."""
        if self.geofencing is None:
            return UNSUPPORTED, f"Fence: not supported by the {self.VEHICLE_NAME}"
        if p1 not in (0, 1, 2):
            return DENIED, "Fence: param1 must be 0, 1 or 2"
        return ACCEPTED, self.geofencing.enable(p1)

    def pause_continue(self, pause: bool) -> tuple[int, str | None]:
        return UNSUPPORTED, f"Pause/continue: not supported by the {self.VEHICLE_NAME}"

    def start_landing_sequence(self) -> tuple[int, str | None]:
        return UNSUPPORTED, f"Land start: not supported by the {self.VEHICLE_NAME}"

    def report_payload(self, item: mi.MissionItem) -> None:
        """A camera, mount or gripper item: reported with a STATUSTEXT; nothing is fitted."""
        cmd = item.command
        if cmd in mc.PAYLOAD_COMMANDS:
            what = "camera" if cmd in mc.CAMERA_COMMANDS else "mount" if cmd in mc.MOUNT_COMMANDS else "gripper"
            self.say(INFO, f"{mc.NAMES[cmd].removeprefix('MAV_CMD_')}: no {what} fitted")

    def request_message(self, name: str) -> None:
        """Ask the MAVLink side to send message `name` now (e.g. FENCE_STATUS on a breach)."""
        self.events.append(Event("send_message", text=name))

    def housekeeping(self, now_us: int) -> None:
        """Servo/relay repeats and the fence check; every vehicle's `update` calls it once per tick."""
        self.servo_relay.update(now_us)
        if self.geofencing is not None:
            landing = self.landed or self.mode.number == self.ROLES.get("LAND")
            self.geofencing.update(now_us, landing)

    @property
    def failsafe_active(self) -> bool:
        return self.failsafes.active

    @property
    def landed_state(self) -> int:
        return ON_GROUND if self.landed else IN_AIR

    def update(self, now_us: int) -> list[float]:
        raise NotImplementedError
