"""Mission items and their validation (pure; the MAVLink mission service converts to them)."""

from __future__ import annotations

import math
from dataclasses import replace

from formats.mission_item import MissionItem

# MAV_CMD numbers used here (common.xml); written out because the core may not import pymavlink
# (tests/unit/test_formats.py pins them, the frames and the results to its dialect)
NAV_WAYPOINT = 16
NAV_LOITER_UNLIM = 17
NAV_LOITER_TIME = 19
NAV_RETURN_TO_LAUNCH = 20
NAV_LAND = 21
NAV_TAKEOFF = 22
DO_JUMP = 177
DO_CHANGE_SPEED = 178
DO_SET_HOME = 179

NAV_COMMANDS = {NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TIME, NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF}
SUPPORTED_COMMANDS = NAV_COMMANDS | {DO_JUMP, DO_CHANGE_SPEED, DO_SET_HOME}

# MAV_FRAME numbers accepted for positions
FRAME_GLOBAL = 0
FRAME_MISSION = 2
FRAME_GLOBAL_RELATIVE_ALT = 3
FRAME_GLOBAL_INT = 5
FRAME_GLOBAL_RELATIVE_ALT_INT = 6
ABSOLUTE_FRAMES = {FRAME_GLOBAL, FRAME_GLOBAL_INT}
RELATIVE_FRAMES = {FRAME_GLOBAL_RELATIVE_ALT, FRAME_GLOBAL_RELATIVE_ALT_INT}

MAX_ALT_M = 10000.0


class MissionItemError(ValueError):
    """An item the vehicle cannot fly; `result` is the MAV_MISSION_RESULT to answer with."""

    def __init__(self, message: str, result: int) -> None:
        super().__init__(message)
        self.result = result


# MAV_MISSION_RESULT values
MISSION_ACCEPTED = 0
MISSION_ERROR = 1
MISSION_UNSUPPORTED_FRAME = 2
MISSION_UNSUPPORTED = 3
MISSION_NO_SPACE = 4
MISSION_INVALID = 5
MISSION_INVALID_PARAM1 = 6
MISSION_INVALID_PARAM2 = 7
MISSION_INVALID_PARAM3 = 8
MISSION_INVALID_PARAM4 = 9
MISSION_INVALID_PARAM5_X = 10
MISSION_INVALID_PARAM6_Y = 11
MISSION_INVALID_PARAM7 = 12
MISSION_INVALID_SEQUENCE = 13
MISSION_DENIED = 14
MISSION_OPERATION_CANCELLED = 15


# The fields (0-3 param1..4, 4 x/lat, 5 y/lon, 6 z/alt) each command reads. The others are
# unused: MAVLink lets a GCS put anything there (MAVSDK sends NaN, QGroundControl 0), and
# ArduPilot ignores them, so validation does too and `normalise_item` sets them to 0.
USED_FIELDS: dict[int, tuple[int, ...]] = {
    NAV_WAYPOINT: (0, 1, 3, 4, 5, 6),  # hold s, acceptance radius m, yaw, position
    NAV_LOITER_UNLIM: (3, 4, 5, 6),
    NAV_LOITER_TIME: (0, 3, 4, 5, 6),
    NAV_RETURN_TO_LAUNCH: (),
    NAV_LAND: (3, 4, 5, 6),
    NAV_TAKEOFF: (3, 4, 5, 6),
    DO_JUMP: (0, 1),  # target seq, repeat count
    DO_CHANGE_SPEED: (0, 1),  # speed type, speed (param3 throttle is not used)
    DO_SET_HOME: (0, 4, 5, 6),
}
YAW_COMMANDS = {NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TIME, NAV_LAND, NAV_TAKEOFF}
_FIELDS = ("param1", "param2", "param3", "param4", "lat_deg", "lon_deg", "alt_m")


def _nan_means_default(command: int, index: int) -> bool:
    """NaN with a MAVLink meaning: yaw "keep the current heading mode"; a waypoint's hold
    time and acceptance radius "the default" (MAVSDK sends NaN for both when not set)."""
    return (index == 3 and command in YAW_COMMANDS) or (command == NAV_WAYPOINT and index in (0, 1))


def normalise_item(item: MissionItem) -> MissionItem:
    """The item as the vehicle stores it: unused fields and NaN-for-default hold/radius 0
    (ArduPilot's defaults), a NaN yaw kept (it means "unchanged"). Unknown commands are
    returned as they are, for validate_item to refuse."""
    used = USED_FIELDS.get(item.command)
    if used is None:
        return item
    changes = {}
    for i, name in enumerate(_FIELDS):
        v = getattr(item, name)
        if i not in used:
            if v != 0.0:
                changes[name] = 0.0
        elif math.isnan(v) and _nan_means_default(item.command, i) and i != 3:
            changes[name] = 0.0
    return replace(item, **changes) if changes else item


def validate_item(item: MissionItem) -> None:
    """Raise MissionItemError if the item is not one this vehicle can fly. Fields the command
    does not use are not checked (see USED_FIELDS)."""
    if item.command not in SUPPORTED_COMMANDS:
        raise MissionItemError(f"item {item.seq}: command {item.command} not supported", MISSION_UNSUPPORTED)
    used = USED_FIELDS[item.command]
    for i, name in enumerate(_FIELDS):
        v = getattr(item, name)
        if i in used and not math.isfinite(v) and not (math.isnan(v) and _nan_means_default(item.command, i)):
            raise MissionItemError(
                f"item {item.seq}: param{i + 1} is not finite",
                MISSION_INVALID_PARAM1 + i if i < 4 else MISSION_INVALID_PARAM5_X + (i - 4),
            )
    item = normalise_item(item)
    if (item.command in NAV_COMMANDS or item.command == DO_SET_HOME) and 4 in used:
        if item.frame not in ABSOLUTE_FRAMES | RELATIVE_FRAMES | {FRAME_MISSION}:
            raise MissionItemError(f"item {item.seq}: frame {item.frame} not supported", MISSION_UNSUPPORTED_FRAME)
        if not -90.0 <= item.lat_deg <= 90.0:
            raise MissionItemError(
                f"item {item.seq}: latitude {item.lat_deg} outside [-90, 90]", MISSION_INVALID_PARAM5_X
            )
        if not -180.0 <= item.lon_deg <= 180.0:
            raise MissionItemError(
                f"item {item.seq}: longitude {item.lon_deg} outside [-180, 180]", MISSION_INVALID_PARAM6_Y
            )
        if abs(item.alt_m) > MAX_ALT_M:
            raise MissionItemError(
                f"item {item.seq}: altitude {item.alt_m} m beyond +-{MAX_ALT_M:g} m", MISSION_INVALID_PARAM7
            )
    if item.command in (NAV_WAYPOINT, NAV_LOITER_TIME) and item.param1 < 0:
        raise MissionItemError(f"item {item.seq}: hold time {item.param1} s is negative", MISSION_INVALID_PARAM1)
    if item.command == NAV_WAYPOINT and item.param2 < 0:
        raise MissionItemError(
            f"item {item.seq}: acceptance radius {item.param2} m is negative", MISSION_INVALID_PARAM2
        )
    if item.command == DO_JUMP and not (item.param1 >= 0 and item.param1 == int(item.param1)):
        raise MissionItemError(f"item {item.seq}: jump target {item.param1} is not an index", MISSION_INVALID_PARAM1)
    if item.command == DO_CHANGE_SPEED and item.param2 < 0 and item.param2 not in (-1.0, -2.0):
        raise MissionItemError(
            f"item {item.seq}: speed {item.param2:g} must be >= 0, -1 (no change) or -2 (default)",
            MISSION_INVALID_PARAM2,
        )


# -- the mission engine ---------------------------------------------------------------------
# The callback name of each command: a vehicle flies NAV command X with start_X(item) and
# verify_X(item, dt_s), and runs DO command X with do_X(item). Adding a command is one entry
# here (and in SUPPORTED_COMMANDS), plus those methods on the vehicles that fly it.
COMMAND_NAMES = {
    NAV_WAYPOINT: "waypoint",
    NAV_LOITER_UNLIM: "loiter_unlim",
    NAV_LOITER_TIME: "loiter_time",
    NAV_RETURN_TO_LAUNCH: "return_to_launch",
    NAV_LAND: "land",
    NAV_TAKEOFF: "takeoff",
    DO_CHANGE_SPEED: "change_speed",
    DO_SET_HOME: "set_home",
    # the rest of ArduCopter's set (autopilot.mission_commands says which vehicle flies which)
    82: "spline_waypoint",
    18: "loiter_turns",
    31: "loiter_to_alt",
    93: "delay",
    112: "condition_delay",
    114: "condition_distance",
    115: "condition_yaw",
    181: "set_relay",
    182: "repeat_relay",
    183: "set_servo",
    184: "repeat_servo",
    189: "land_start",
    193: "pause_continue",
    195: "set_roi_location",
    197: "set_roi_none",
    201: "set_roi",
    207: "fence_enable",
    222: "guided_limits",
}
NAV_LAST = 95  # AP_Mission: ids up to MAV_CMD_NAV_LAST are NAV commands
CONDITION_LAST = 159  # ... then CONDITION commands up to MAV_CMD_CONDITION_LAST, then DO commands


def is_nav(command: int) -> bool:
    return command <= NAV_LAST


def is_condition(command: int) -> bool:
    return NAV_LAST < command <= CONDITION_LAST


# what verify_X returns
RUNNING = 0  # the NAV item is still being flown
REACHED = 1  # done: report it reached, go on with the next item
FINISHED = 2  # done and the mission ends here (a landing, a return to launch)

MAX_DO_CHAIN = 1000  # DO items run in one go before giving up (a DO_JUMP loop without NAV items)


class MissionCommands:
    """A vehicle's half of the mission: how it starts and verifies each NAV command and runs each
    DO command it supports. Subclasses define `start_<name>` / `verify_<name>` (NAV) and
    `do_<name>` (DO) for the names in COMMAND_NAMES; a command without a handler is skipped
    (a NAV one counts as reached at once), as ArduPilot skips commands the vehicle does not know.
    `complete` and `idle` are hooks."""

    def __init__(self, stack) -> None:
        self.stack = stack
        self.engine: MissionEngine | None = None

    def start(self, item: MissionItem) -> None:
        handler = getattr(self, "start_" + COMMAND_NAMES.get(item.command, ""), None)
        if handler is not None:
            handler(item)

    def verify(self, item: MissionItem, dt_s: float) -> int:
        """RUNNING, REACHED or FINISHED; a NAV command without a handler is passed (REACHED)."""
        handler = getattr(self, "verify_" + COMMAND_NAMES.get(item.command, ""), None)
        return REACHED if handler is None else handler(item, dt_s)

    def do(self, item: MissionItem) -> None:
        handler = getattr(self, "do_" + COMMAND_NAMES.get(item.command, ""), None)
        if handler is not None:
            handler(item)
        elif hasattr(self.stack, "report_payload"):
            self.stack.report_payload(item)  # camera, mount, gripper: reported only

    # DO items every vehicle runs the same way (AP_Mission's shared handlers): servo and relay
    # outputs through the stack, camera/mount/gripper items reported without moving anything
    def _say(self, result: tuple[int, str | None]) -> None:
        if result[1]:
            self.stack.say(6, result[1])

    def do_set_servo(self, item: MissionItem) -> None:
        self._say(self.stack.do_set_servo(int(item.param1), int(item.param2)))

    def do_repeat_servo(self, item: MissionItem) -> None:
        self._say(self.stack.do_repeat_servo(int(item.param1), int(item.param2), int(item.param3), item.param4))

    def do_set_relay(self, item: MissionItem) -> None:
        self._say(self.stack.do_set_relay(int(item.param1), int(item.param2)))

    def do_repeat_relay(self, item: MissionItem) -> None:
        self._say(self.stack.do_repeat_relay(int(item.param1), int(item.param2), item.param3))

    def do_fence_enable(self, item: MissionItem) -> None:
        self._say(self.stack.fence_enable(int(item.param1)))

    def do_change_speed(self, item: MissionItem) -> None:
        """DO_CHANGE_SPEED: param2 m/s (if > 0) becomes the leg speed."""
        if item.param2 > 0:
            self.stack.set_speed_override(item.param2)

    def do_set_home(self, item: MissionItem) -> None:
        """DO_SET_HOME: param1 = 1 the present position, else the item's."""
        self.stack.set_home_from_item(item)

    def complete(self, last: MissionItem | None, announce: bool) -> None:
        """The mission ended: after `last` (a FINISHED item) or past the end (last None);
        `announce` is False when it had already ended before."""

    def idle(self, dt_s: float) -> None:
        """Called each run once the mission is over."""


class MissionEngine:
    """The mission as ArduPilot's AP_Mission runs it: the item list (the stack's
    `mission_items`, item 0 is home), the current NAV item, DO_JUMP counters and the DO items.

    Starting at an index runs the DO items from there up to the next NAV item, in order
    (DO_JUMP here: jump param1, param2 more times, -1 for ever), then starts that NAV item and
    reports it in MISSION_CURRENT. Each `update` verifies the NAV item; once it is done it is
    reported in MISSION_ITEM_REACHED and the next index is started. MISSION_CURRENT and
    MISSION_ITEM_REACHED carry NAV items only, on every vehicle (ArduPilot's AP_Mission never
    verifies a DO_JUMP; this emulator also leaves the other DO items out of
    MISSION_ITEM_REACHED, which ArduPilot reports once executed: the recorded reference flights
    hold the NAV-only behaviour). Past the last item the mission is complete.

    A CONDITION item among those DO items (CONDITION_DELAY, _DISTANCE, _YAW) holds back the DO
    items after it: they run once its `verify_<name>` says REACHED, while the NAV item flies;
    if the NAV item is done first, they are dropped (AP_Mission's do-command slot). A DO_JUMP
    after a CONDITION is followed at once (it ends the held-back part)."""

    def __init__(self, stack, commands: MissionCommands) -> None:
        self.stack = stack
        self.commands = commands
        commands.engine = self
        self.started = False
        self.done = False
        self.index = 0
        self.jump_counts: dict[int, int] = {}
        self.prev_nav: MissionItem | None = None  # the NAV item reached just before this one
        self.condition: MissionItem | None = None  # the CONDITION item holding back `held`
        self.held: list[MissionItem] = []

    @property
    def items(self) -> list[MissionItem]:
        return self.stack.mission_items

    def current_item(self) -> MissionItem | None:
        """The NAV item being flown, or None once the mission is over."""
        if self.done or not 1 <= self.index < len(self.items):
            return None
        return self.items[self.index]

    def start(self) -> None:
        """Start (or resume) at the stack's mission_current; after a completed mission, at 1."""
        first = self.stack.mission_current if self.stack.mission_current >= 1 and not self.done else 1
        self.started = True
        self.done = False
        self.jump_counts = {}
        self.begin(first)

    def begin(self, index: int) -> None:
        """Run the DO items from `index` up to the next NAV item and start that (or complete)."""
        self.prev_nav = None
        self._advance(index)

    def _advance(self, index: int) -> None:
        items = self.items
        chain = 0
        self.condition = None
        self.held = []
        while 1 <= index < len(items) and not is_nav(items[index].command) and chain < MAX_DO_CHAIN:
            it = items[index]
            chain += 1
            if it.command != DO_JUMP and (self.condition is not None or is_condition(it.command)):
                if self.condition is None:
                    self.condition = it
                    self.commands.start(it)
                else:
                    self.held.append(it)
                index += 1
                continue
            index = self._run_do(it)
        self.index = index
        if not 1 <= index < len(items) or not is_nav(items[index].command):
            self._complete(None)
            return
        self.stack.set_mission_current(index)
        self.commands.start(items[index])

    def _run_do(self, item: MissionItem) -> int:
        if item.command == DO_JUMP:
            target, repeat = int(item.param1), int(item.param2)
            done = self.jump_counts.get(item.seq, 0)
            if repeat < 0 or done < repeat:
                self.jump_counts[item.seq] = done + 1
                return target
            return item.seq + 1
        self.commands.do(item)
        return item.seq + 1

    def update(self, dt_s: float) -> None:
        """Verify the current NAV item (call it from the AUTO mode's run)."""
        item = self.current_item()
        if item is None:
            self.commands.idle(dt_s)
            return
        result = self.commands.verify(item, dt_s)
        if result == RUNNING and self.condition is not None:
            if self.commands.verify(self.condition, dt_s) != RUNNING:
                self._release()
        if result == REACHED:
            self.stack.mission_item_reached(item.seq)
            self.prev_nav = item
            self._advance(item.seq + 1)
        elif result == FINISHED:
            self.finish_current()

    def _release(self) -> None:
        """The condition is true: run the held-back items up to the next CONDITION."""
        held, self.held, self.condition = self.held, [], None
        for k, it in enumerate(held):
            if is_condition(it.command):
                self.condition = it
                self.held = held[k + 1 :]
                self.commands.start(it)
                return
            self.commands.do(it)

    def finish_current(self) -> None:
        """The current NAV item ended the flight (a touchdown): report it and end the mission."""
        item = self.current_item()
        if item is None:
            return
        self.stack.mission_item_reached(item.seq)
        self._complete(item)

    def _complete(self, last: MissionItem | None) -> None:
        announce = not self.done
        self.done = True
        self.index = len(self.items)
        self.commands.complete(last, announce)
