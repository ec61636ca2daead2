"""The mission command set: MAV_CMD numbers and names, which commands each vehicle flies
(with what each does) and which it refuses (with the reason), and each command's parameter
checks. Pure: the mission service asks `CommandSet.validate` at upload, the mission engine
asks `kind` whether an item is NAV, CONDITION or DO.

Semantics are ArduCopter's (its wiki's mission-command list, `AP_Mission.cpp`,
`ArduCopter/mode_auto.cpp`); ArduPlane's and Blimp's subsets come from `ArduPlane/commands_logic.cpp`
and `Blimp/mode_auto.cpp`. Numbers are MAVLink common.xml (pinned to pymavlink's by a test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from autopilot import mission as mi

# -- MAV_CMD numbers --------------------------------------------------------------------------
NAV_WAYPOINT = 16
NAV_LOITER_UNLIM = 17
NAV_LOITER_TURNS = 18
NAV_LOITER_TIME = 19
NAV_RETURN_TO_LAUNCH = 20
NAV_LAND = 21
NAV_TAKEOFF = 22
NAV_CONTINUE_AND_CHANGE_ALT = 30
NAV_LOITER_TO_ALT = 31
NAV_SPLINE_WAYPOINT = 82
NAV_ALTITUDE_WAIT = 83
NAV_VTOL_TAKEOFF = 84
NAV_VTOL_LAND = 85
NAV_GUIDED_ENABLE = 92
NAV_DELAY = 93
NAV_PAYLOAD_PLACE = 94
NAV_LAST = 95
CONDITION_DELAY = 112
CONDITION_CHANGE_ALT = 113
CONDITION_DISTANCE = 114
CONDITION_YAW = 115
CONDITION_LAST = 159
DO_SET_MODE = 176
DO_JUMP = 177
DO_CHANGE_SPEED = 178
DO_SET_HOME = 179
DO_SET_PARAMETER = 180
DO_SET_RELAY = 181
DO_REPEAT_RELAY = 182
DO_SET_SERVO = 183
DO_REPEAT_SERVO = 184
DO_FLIGHTTERMINATION = 185
DO_CHANGE_ALTITUDE = 186
DO_RETURN_PATH_START = 188
DO_LAND_START = 189
DO_GO_AROUND = 191
DO_REPOSITION = 192
DO_PAUSE_CONTINUE = 193
DO_SET_REVERSE = 194
DO_SET_ROI_LOCATION = 195
DO_SET_ROI_WPNEXT_OFFSET = 196
DO_SET_ROI_NONE = 197
DO_CONTROL_VIDEO = 200
DO_SET_ROI = 201
DO_DIGICAM_CONFIGURE = 202
DO_DIGICAM_CONTROL = 203
DO_MOUNT_CONFIGURE = 204
DO_MOUNT_CONTROL = 205
DO_SET_CAM_TRIGG_DIST = 206
DO_FENCE_ENABLE = 207
DO_PARACHUTE = 208
DO_MOTOR_TEST = 209
DO_INVERTED_FLIGHT = 210
DO_GRIPPER = 211
DO_AUTOTUNE_ENABLE = 212
DO_SET_CAM_TRIGG_INTERVAL = 214
DO_SET_RESUME_REPEAT_DIST = 215
DO_SPRAYER = 216
DO_SEND_SCRIPT_MESSAGE = 217
DO_AUX_FUNCTION = 218
DO_GUIDED_LIMITS = 222
DO_ENGINE_CONTROL = 223
SET_CAMERA_ZOOM = 531
SET_CAMERA_FOCUS = 532
DO_GIMBAL_MANAGER_PITCHYAW = 1000
DO_GIMBAL_MANAGER_CONFIGURE = 1001
IMAGE_START_CAPTURE = 2000
IMAGE_STOP_CAPTURE = 2001
DO_TRIGGER_CONTROL = 2003
VIDEO_START_CAPTURE = 2500
VIDEO_STOP_CAPTURE = 2501
DO_VTOL_TRANSITION = 3000
DO_WINCH = 42600
NAV_SCRIPT_TIME = 42702
NAV_ATTITUDE_TIME = 42703

NAMES: dict[int, str] = {
    v: "MAV_CMD_" + k
    for k, v in dict(globals()).items()
    if k.isupper() and isinstance(v, int) and k not in ("NAV_LAST", "CONDITION_LAST")
}

# MAV_ROI modes (DO_SET_ROI param1)
ROI_NONE, ROI_WPNEXT, ROI_WPINDEX, ROI_LOCATION, ROI_TARGET = range(5)

NAV, CONDITION, DO = "NAV", "CONDITION", "DO"

CAMERA_COMMANDS = {
    DO_CONTROL_VIDEO,
    DO_DIGICAM_CONFIGURE,
    DO_DIGICAM_CONTROL,
    DO_SET_CAM_TRIGG_DIST,
    DO_SET_CAM_TRIGG_INTERVAL,
    SET_CAMERA_ZOOM,
    SET_CAMERA_FOCUS,
    IMAGE_START_CAPTURE,
    IMAGE_STOP_CAPTURE,
    DO_TRIGGER_CONTROL,
    VIDEO_START_CAPTURE,
    VIDEO_STOP_CAPTURE,
}
MOUNT_COMMANDS = {DO_MOUNT_CONFIGURE, DO_MOUNT_CONTROL, DO_GIMBAL_MANAGER_PITCHYAW, DO_GIMBAL_MANAGER_CONFIGURE}
GRIPPER_COMMANDS = {DO_GRIPPER}
PAYLOAD_COMMANDS = CAMERA_COMMANDS | MOUNT_COMMANDS | GRIPPER_COMMANDS
# commands that carry a location in x/y/z (checked for latitude/longitude/altitude)
POSITION_COMMANDS = {
    NAV_WAYPOINT,
    NAV_LOITER_UNLIM,
    NAV_LOITER_TURNS,
    NAV_LOITER_TIME,
    NAV_RETURN_TO_LAUNCH,
    NAV_LAND,
    NAV_TAKEOFF,
    NAV_SPLINE_WAYPOINT,
    NAV_LOITER_TO_ALT,
    NAV_CONTINUE_AND_CHANGE_ALT,
    NAV_PAYLOAD_PLACE,
    DO_SET_HOME,
    DO_SET_ROI,
    DO_SET_ROI_LOCATION,
    DO_LAND_START,
}

SERVO_CHANNELS = 16
RELAYS = 6  # RELAY1..RELAY6 (ArduPilot numbers relay instances 0..5 in MAVLink)
PWM_MAX = 3000


def command_name(cmd: int) -> str:
    """ "MAV_CMD_NAV_SPLINE_WAYPOINT (82)", or "command 12345" for a number this module does not know."""
    name = NAMES.get(cmd)
    return f"{name} ({cmd})" if name else f"command {cmd}"


def kind(cmd: int) -> str:
    """AP_Mission's classes: NAV (ids up to NAV_LAST), CONDITION (up to CONDITION_LAST), else DO."""
    if cmd <= NAV_LAST:
        return NAV
    if cmd <= CONDITION_LAST:
        return CONDITION
    return DO


def _err(item: mi.MissionItem, text: str, result: int) -> mi.MissionItemError:
    e = mi.MissionItemError(f"item {item.seq}: {command_name(item.command)}: {text}", result)
    e.command = item.command
    return e


def _is_int(v: float) -> bool:
    return math.isfinite(v) and v == int(v)


def _check_repeat(item: mi.MissionItem, count: float, count_p: int, cycle_s: float, cycle_p: int) -> None:
    """A DO_REPEAT_* item's repeat count (>= 1, -1 forever) and cycle time (> 0)."""
    if not (_is_int(count) and (count >= 1 or count == -1)):
        raise _err(item, f"repeat count {count:g} must be >= 1 (-1 forever)", count_p)
    if not cycle_s > 0:
        raise _err(item, f"cycle time {cycle_s:g} s must be positive", cycle_p)


def check_params(item: mi.MissionItem) -> None:
    """Per-command parameter checks (ranges ArduPilot's AP_Mission conversion or the
    MAVLink definition imposes). Raises MissionItemError naming the parameter."""
    c, p1, p2, p3, p4 = item.command, item.param1, item.param2, item.param3, item.param4
    P1, P2, P3, P4 = (
        mi.MISSION_INVALID_PARAM1,
        mi.MISSION_INVALID_PARAM2,
        mi.MISSION_INVALID_PARAM3,
        mi.MISSION_INVALID_PARAM4,
    )
    if c in (NAV_WAYPOINT, NAV_SPLINE_WAYPOINT, NAV_LOITER_TIME) and p1 < 0:
        raise _err(item, f"hold time {p1:g} s is negative", P1)
    if c == NAV_WAYPOINT and p2 < 0:
        raise _err(item, f"acceptance radius {p2:g} m is negative", P2)
    if c == NAV_LOITER_TURNS:
        if not 0 < p1 <= 255:
            raise _err(item, f"turns {p1:g} outside (0, 255]", P1)
        if abs(p3) > 25500:
            raise _err(item, f"radius {p3:g} m beyond 25500 m", P3)
    if c == NAV_DELAY:
        if p1 < 0 and p1 != -1:
            raise _err(item, f"delay {p1:g} s must be >= 0, or -1 to wait for a time of day", P1)
        if p1 == -1:
            for v, hi, res, what in ((p2, 23, P2, "hour"), (p3, 59, P3, "minute"), (p4, 59, P4, "second")):
                if not (_is_int(v) and (0 <= v <= hi or (v == -1 and what == "hour"))):
                    raise _err(item, f"{what} {v:g} outside 0..{hi}", res)
    if c in (CONDITION_DELAY, CONDITION_DISTANCE) and p1 < 0:
        raise _err(item, f"{'delay' if c == CONDITION_DELAY else 'distance'} {p1:g} is negative", P1)
    if c == CONDITION_YAW:
        if not -360.0 <= p1 <= 360.0:
            raise _err(item, f"angle {p1:g} deg outside [-360, 360]", P1)
        if p2 < 0:
            raise _err(item, f"rate {p2:g} deg/s is negative", P2)
        if p3 not in (-1.0, 0.0, 1.0):
            raise _err(item, f"direction {p3:g} must be -1 (ccw), 0 (shortest) or 1 (cw)", P3)
        if p4 not in (0.0, 1.0):
            raise _err(item, f"relative flag {p4:g} must be 0 or 1", P4)
    if c == DO_JUMP:
        if not (_is_int(p1) and p1 >= 0):
            raise _err(item, f"jump target {p1:g} is not an index", P1)
        if not (_is_int(p2) and p2 >= -1):
            raise _err(item, f"repeat count {p2:g} must be an integer >= -1 (-1 forever)", P2)
    if c == DO_CHANGE_SPEED:
        if not (_is_int(p1) and 0 <= p1 <= 3):
            raise _err(item, f"speed type {p1:g} outside 0..3", P1)
        if p2 < 0 and p2 not in (-1.0, -2.0):
            raise _err(item, f"speed {p2:g} m/s is negative", P2)
    if c == DO_SET_HOME and p1 not in (0.0, 1.0):
        raise _err(item, f"param1 {p1:g} must be 1 (current position) or 0 (the location)", P1)
    if c in (DO_SET_SERVO, DO_REPEAT_SERVO):
        if not (_is_int(p1) and 1 <= p1 <= SERVO_CHANNELS):
            raise _err(item, f"servo {p1:g} outside 1..{SERVO_CHANNELS}", P1)
        if not (_is_int(p2) and 0 <= p2 <= PWM_MAX):
            raise _err(item, f"PWM {p2:g} outside 0..{PWM_MAX}", P2)
    if c == DO_REPEAT_SERVO:
        _check_repeat(item, p3, P3, p4, P4)
    if c in (DO_SET_RELAY, DO_REPEAT_RELAY) and not (_is_int(p1) and 0 <= p1 < RELAYS):
        raise _err(item, f"relay {p1:g} outside 0..{RELAYS - 1}", P1)
    if c == DO_SET_RELAY and p2 not in (0.0, 1.0, 2.0):
        raise _err(item, f"setting {p2:g} must be 0 (off), 1 (on) or 2 (toggle)", P2)
    if c == DO_REPEAT_RELAY:
        _check_repeat(item, p2, P2, p3, P3)
    if c == DO_SET_ROI and not (_is_int(p1) and 0 <= p1 <= ROI_TARGET):
        raise _err(item, f"ROI mode {p1:g} outside 0..4", P1)
    if c == DO_FENCE_ENABLE and p1 not in (0.0, 1.0, 2.0):
        raise _err(item, f"param1 {p1:g} must be 0 (disable), 1 (enable) or 2 (disable the floor)", P1)
    if c == DO_PAUSE_CONTINUE and p1 not in (0.0, 1.0):
        raise _err(item, f"param1 {p1:g} must be 0 (pause) or 1 (continue)", P1)
    if c == DO_GUIDED_LIMITS:
        if p1 < 0:
            raise _err(item, f"timeout {p1:g} s is negative", P1)
        if p4 < 0:
            raise _err(item, f"horizontal limit {p4:g} m is negative", P4)
        if p3 != 0 and p2 > p3:
            raise _err(item, f"minimum altitude {p2:g} m above the maximum {p3:g} m", P2)


@dataclass(frozen=True)
class CommandSet:
    """What one vehicle does with each command: `supported` maps a command to a one-line
    description of what the vehicle does with it, `refused` to the reason it cannot."""

    vehicle: str
    supported: dict[int, str]
    refused: dict[int, str] = field(default_factory=dict)

    def validate(self, item: mi.MissionItem) -> None:
        """Raise MissionItemError (MAV_MISSION_UNSUPPORTED naming the command and the reason,
        or the INVALID_PARAMn of the bad value) unless the vehicle can fly `item`."""
        if item.command not in self.supported:
            reason = self.refused.get(item.command, f"not supported by the {self.vehicle}")
            raise _err(item, reason, mi.MISSION_UNSUPPORTED)
        values = (item.param1, item.param2, item.param3, item.param4, item.lat_deg, item.lon_deg, item.alt_m)
        for i, v in enumerate(values):
            if not math.isfinite(v) and not (i == 3 and math.isnan(v)):  # NaN yaw = "unchanged"
                res = mi.MISSION_INVALID_PARAM1 + i if i < 4 else mi.MISSION_INVALID_PARAM5_X + (i - 4)
                raise _err(item, f"param{i + 1} is not finite", res)
        if item.command in POSITION_COMMANDS:
            if item.frame not in mi.ABSOLUTE_FRAMES | mi.RELATIVE_FRAMES | {mi.FRAME_MISSION}:
                raise _err(item, f"frame {item.frame} not supported", mi.MISSION_UNSUPPORTED_FRAME)
            if not -90.0 <= item.lat_deg <= 90.0:
                raise _err(item, f"latitude {item.lat_deg} outside [-90, 90]", mi.MISSION_INVALID_PARAM5_X)
            if not -180.0 <= item.lon_deg <= 180.0:
                raise _err(item, f"longitude {item.lon_deg} outside [-180, 180]", mi.MISSION_INVALID_PARAM6_Y)
            if abs(item.alt_m) > mi.MAX_ALT_M:
                raise _err(item, f"altitude {item.alt_m} m beyond +-{mi.MAX_ALT_M:g} m", mi.MISSION_INVALID_PARAM7)
        check_params(item)

    def describe(self) -> list[tuple[str, str]]:
        """(name, what it does) for every supported command, in number order (README table)."""
        return [(NAMES[c].removeprefix("MAV_CMD_"), self.supported[c]) for c in sorted(self.supported)]


_PAYLOAD_NOTE = "accepted and reported with a STATUSTEXT; no camera, mount or gripper is modelled, nothing moves"
_SERVO_RELAY = {
    DO_SET_SERVO: "sets SERVOn to a PWM (not a motor output); seen in SERVO_OUTPUT_RAW and on CAN",
    DO_REPEAT_SERVO: "toggles SERVOn between the PWM and its trim (1500), count cycles of the given period",
    DO_SET_RELAY: "relay n on/off/toggle, shown as SERVO(13+n) at 2000/1000 us",
    DO_REPEAT_RELAY: "toggles relay n, count cycles of the given period",
}
_FENCE_ENABLE_NOTE = "param1 1 enables the fence, 0 disables it, 2 disables the floor only"
_COMMON_DO = {
    DO_JUMP: "jumps to an item, repeat times (-1 forever)",
    DO_CHANGE_SPEED: "sets the horizontal speed (param2 m/s; -1 no change)",
    DO_SET_HOME: "home at the current position (param1 1) or at the item's location",
    **_SERVO_RELAY,
    **{c: _PAYLOAD_NOTE for c in PAYLOAD_COMMANDS},
}

COPTER = CommandSet(
    "copter",
    {
        NAV_WAYPOINT: "flies a straight leg to the location (0,0 = here); param1 > 0: stops there and holds "
        "param1 s (param2 acceptance radius, 0 = WPNAV_RADIUS); param1 0 and a WAYPOINT / LOITER item next: "
        "flies through without stopping, the corner rounded (ArduCopter's fast waypoints; WP_PASS_THRU 0 stops)",
        NAV_LOITER_UNLIM: "flies to the location and holds it until the mode or current item changes",
        NAV_LOITER_TURNS: "circles the location param1 turns at radius abs(param3) m (0 = CIRCLE_RADIUS), "
        "clockwise, counter-clockwise if param3 < 0",
        NAV_LOITER_TIME: "flies to the location and holds it param1 s",
        NAV_RETURN_TO_LAUNCH: "RTL: to the nearest rally point or home (RALLY_LIMIT_KM), then lands",
        NAV_LAND: "lands at the location, or here if lat/lon are 0",
        NAV_TAKEOFF: "climbs vertically to the altitude",
        NAV_SPLINE_WAYPOINT: "flies a smooth curve (cubic Hermite through the points) to the location; holds param1 s",
        NAV_DELAY: "holds position param1 s, or (param1 -1) until the UTC time of day param2:param3:param4",
        CONDITION_DELAY: "holds back the DO items after it for param1 s",
        CONDITION_DISTANCE: "holds back the DO items after it until within param1 m of the waypoint",
        CONDITION_YAW: "turns the nose to param1 deg (absolute, or relative if param4 1) at param2 deg/s, "
        "param3 -1 ccw / 1 cw / 0 shortest",
        DO_SET_ROI: "points the nose at the location (0,0,0 = ROI off)",
        DO_SET_ROI_LOCATION: "points the nose at the location until ROI_NONE",
        DO_SET_ROI_NONE: "stops pointing at the ROI; yaw goes back to WP_YAW_BEHAVIOR",
        DO_LAND_START: "marks the start of a landing sequence (MAV_CMD_DO_LAND_START jumps here)",
        DO_PAUSE_CONTINUE: "param1 0 pauses the mission (holds position) until DO_PAUSE_CONTINUE 1 is sent",
        DO_FENCE_ENABLE: _FENCE_ENABLE_NOTE,
        DO_GUIDED_LIMITS: "stored, reported; used by NAV_GUIDED_ENABLE, which this vehicle does not fly",
        **_COMMON_DO,
    },
    {
        NAV_PAYLOAD_PLACE: "no payload or gripper is modelled, so there is nothing to place",
        NAV_GUIDED_ENABLE: "no companion computer takes over here",
        NAV_LOITER_TO_ALT: "an ArduPlane command (ArduCopter refuses it too)",
        NAV_CONTINUE_AND_CHANGE_ALT: "an ArduPlane command",
        NAV_VTOL_TAKEOFF: "a QuadPlane command",
        NAV_VTOL_LAND: "a QuadPlane command",
        DO_PARACHUTE: "no parachute is modelled",
        DO_WINCH: "no winch is modelled",
        DO_SPRAYER: "no sprayer is modelled",
        DO_SET_RESUME_REPEAT_DIST: "mission resume with rewind is not implemented",
        DO_AUX_FUNCTION: "no auxiliary functions are implemented",
        DO_SEND_SCRIPT_MESSAGE: "no scripting",
        NAV_SCRIPT_TIME: "no scripting",
        NAV_ATTITUDE_TIME: "not implemented",
        DO_SET_PARAMETER: "ArduCopter does not run it from a mission",
    },
)

_PAYLOAD_AND_OUTPUTS = {
    **_SERVO_RELAY,
    **{c: _PAYLOAD_NOTE for c in PAYLOAD_COMMANDS},
    DO_FENCE_ENABLE: _FENCE_ENABLE_NOTE,
}
_NO_COPTER_EXTRAS = {
    NAV_SPLINE_WAYPOINT: "{v} flies straight legs only",
    NAV_LOITER_TURNS: "{v} does not circle a point in AUTO",
    NAV_DELAY: "{v} cannot hold in place for a delay",
    CONDITION_DELAY: "{v} runs no CONDITION items",
    CONDITION_DISTANCE: "{v} runs no CONDITION items",
    CONDITION_YAW: "{v} does not yaw to a heading in AUTO",
    DO_SET_ROI: "{v} has no ROI yaw",
    DO_SET_ROI_LOCATION: "{v} has no ROI yaw",
    DO_SET_ROI_NONE: "{v} has no ROI yaw",
    DO_PAUSE_CONTINUE: "{v} cannot pause in AUTO",
    DO_GUIDED_LIMITS: "{v} has no GUIDED mission items",
}


def _refusals(vehicle: str, extra: dict[int, str]) -> dict[int, str]:
    out = {c: r.format(v=vehicle) for c, r in _NO_COPTER_EXTRAS.items()}
    out.update({c: r for c, r in COPTER.refused.items()})
    out.update(extra)
    return out


def _command_set(vehicle: str, supported: dict[int, str], refused: dict[int, str]) -> CommandSet:
    """A CommandSet whose refusals leave out what it supports."""
    return CommandSet(vehicle, supported, {c: r for c, r in refused.items() if c not in supported})


# Blimp (airship and DORA): ArduPilot's Blimp AUTO flies NAV_WAYPOINT legs (Blimp/mode_auto.cpp);
# here each airship flies what its model allows (its own checks follow: the seed 000 airship
# flies one straight track, DORA hover points), plus AP_Mission's shared DO items.
BLIMP = _command_set(
    "airship",
    {
        NAV_WAYPOINT: "flies to the point (airship: an along-track point and altitude; DORA: a hover point)",
        NAV_LOITER_TIME: "holds the point param1 s",
        NAV_LOITER_UNLIM: "holds the point",
        NAV_TAKEOFF: "climbs to the altitude",
        NAV_LAND: "descends and lands",
        NAV_RETURN_TO_LAUNCH: "DORA: returns and lands (the seed 000 airship cannot turn back and refuses it)",
        DO_JUMP: "DORA: jumps (the seed 000 airship's track never comes back and refuses it)",
        DO_CHANGE_SPEED: "sets the cruise speed (param2 m/s)",
        DO_SET_HOME: "home at the current position or the location",
        **_PAYLOAD_AND_OUTPUTS,
    },
    _refusals("a Blimp", {}),
)

# ArduPlane's set (ArduPlane/commands_logic.cpp), as far as the seed 003 747 (lateral-directional,
# in cruise at one airspeed and altitude) can fly it
PLANE = _command_set(
    "b747",
    {
        NAV_WAYPOINT: "flies an L1 leg to the point at the cruise altitude (relative altitude 0); reached inside "
        "WP_RADIUS (or param2 if larger) or past the finish line",
        NAV_LOITER_UNLIM: "circles the point at WP_LOITER_RAD, clockwise",
        NAV_LOITER_TIME: "circles the point at WP_LOITER_RAD for param1 s, counted from reaching the circle",
        NAV_LOITER_TURNS: "circles the point param1 turns at radius abs(param3) m (0 = WP_LOITER_RAD; "
        "negative = counter-clockwise; below the 747's turn radius at ROLL_LIMIT_DEG refused)",
        NAV_LOITER_TO_ALT: "circles the point (radius param2) until at the altitude: the lateral model holds "
        "its altitude, so only the held one is accepted and the item is done on reaching the circle",
        NAV_RETURN_TO_LAUNCH: "switches to RTL: flies to the nearest rally point or home and circles it",
        DO_JUMP: "jumps to an item, repeat times (-1 forever)",
        DO_CHANGE_SPEED: "accepted for the trim airspeed or -1/-2 (no change); another speed is refused at "
        "upload (one linear model at its trim airspeed)",
        DO_SET_HOME: "home at the current position or the location",
        DO_LAND_START: "accepted as a marker; the landing after it cannot be flown (NAV_LAND is refused)",
        **_PAYLOAD_AND_OUTPUTS,
    },
    _refusals(
        "the 747 model",
        {
            NAV_TAKEOFF: "the 747 model starts airborne in cruise and cannot take off",
            NAV_LAND: "the 747 model is a cruise model (no flare, no ground contact) and cannot land",
            NAV_CONTINUE_AND_CHANGE_ALT: "the 747 model holds its cruise altitude (lateral model)",
            NAV_SPLINE_WAYPOINT: "ArduPlane has no spline waypoints",
            NAV_DELAY: "a fixed wing cannot hold in place for a delay",
            CONDITION_DELAY: "the 747 here runs no CONDITION items (ArduPlane does)",
            CONDITION_DISTANCE: "the 747 here runs no CONDITION items (ArduPlane does)",
            CONDITION_YAW: "a fixed wing does not yaw to a heading in AUTO",
            DO_PAUSE_CONTINUE: "the 747 here cannot pause a mission",
        },
    ),
)

BY_VEHICLE = {"copter": COPTER, "airship": BLIMP, "dora": BLIMP, "b747": PLANE}
