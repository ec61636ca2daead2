"""Random, well-framed MAVLink messages of every dialect type for the fuzz tests, with the
values that break handlers: NaN, +-inf, huge, negative and each integer type's boundaries.

Two sources of choices share one generator: `RandomSource` (a seeded random.Random, for the
in-process test) and `ByteSource` (the bytes of a coverage-guided fuzzer's input, so that
the fuzzer's mutations steer the choices and a saved corpus file replays the same message)."""

from __future__ import annotations

import math
import os
import random
import struct

os.environ.setdefault("MAVLINK20", "1")

from pymavlink.dialects.v20 import ardupilotmega as m

# Floats a handler must refuse or ignore. Deliberately no small positive values: a valid 1 or
# 5 can legitimately steer the vehicle (a mode number, a speed), which is not what the hover
# assertion is about. 0 and -1 are the boundary and negative cases.
NASTY_FLOATS = (
    math.nan,
    math.inf,
    -math.inf,
    3.4028235e38,
    -3.4028235e38,
    1e38,
    -1e38,
    1e9,
    -1e9,
    -1.0,
    -2.0,
    0.0,
    -0.0,
    1e-45,
    -360.5,
    -91.0,
    -181.0,
    65535.0,
    1e6,
)
INT_RANGES = {
    "uint8_t": (0, 0xFF),
    "int8_t": (-0x80, 0x7F),
    "uint16_t": (0, 0xFFFF),
    "int16_t": (-0x8000, 0x7FFF),
    "uint32_t": (0, 0xFFFFFFFF),
    "int32_t": (-0x80000000, 0x7FFFFFFF),
    "uint64_t": (0, 0xFFFFFFFFFFFFFFFF),
    "int64_t": (-0x8000000000000000, 0x7FFFFFFFFFFFFFFF),
    "uint8_t_mavlink_version": (0, 0xFF),
}
# Valid pilot input steers too: MANUAL_CONTROL's x, y, z, r are drawn only from values the
# vehicle must ignore (INT16_MAX "unused" and anything outside -1000..1000).
# Commands that are valid with any (or no) parameters: they steer the vehicle whatever the
# fuzzer puts in them (LAND, RTL, LOITER, MISSION_START ...), so the hover check cannot hold
# when they are drawn. Their refusal paths have no parameters to fuzz.
STEERING_WITHOUT_PARAMS = {
    m.MAV_CMD_NAV_LAND,
    m.MAV_CMD_NAV_RETURN_TO_LAUNCH,
    m.MAV_CMD_NAV_LOITER_UNLIM,
    m.MAV_CMD_MISSION_START,
    m.MAV_CMD_DO_SET_HOME,
    m.MAV_CMD_DO_SET_MODE,  # any real mode number is valid (SET_MODE: see draw_int)
    m.MAV_CMD_CONDITION_YAW,
}  # 0 (a boundary value) is a valid heading
FUZZ_COMMANDS = sorted(
    c
    for c in (
        m.MAV_CMD_COMPONENT_ARM_DISARM,
        m.MAV_CMD_DO_SET_MODE,
        m.MAV_CMD_NAV_TAKEOFF,
        m.MAV_CMD_DO_CHANGE_SPEED,
        m.MAV_CMD_DO_SET_MISSION_CURRENT,
        m.MAV_CMD_DO_REPOSITION,
        m.MAV_CMD_SET_MESSAGE_INTERVAL,
        m.MAV_CMD_GET_MESSAGE_INTERVAL,
        m.MAV_CMD_REQUEST_MESSAGE,
        m.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
        m.MAV_CMD_DO_MOTOR_TEST,
        m.MAV_CMD_PREFLIGHT_CALIBRATION,
        m.MAV_CMD_DO_FLIGHTTERMINATION,
        m.MAV_CMD_DO_SET_SERVO,
    )
    if c not in STEERING_WITHOUT_PARAMS
)
MESSAGE_CLASSES = sorted(m.mavlink_map.values(), key=lambda c: c.id)
# the messages the vehicle has handlers for, drawn one time in three so that they get most
# of the fuzz (every other type is still drawn)
FOCUS = [
    m.mavlink_map[i]
    for i in (
        m.MAVLINK_MSG_ID_COMMAND_LONG,
        m.MAVLINK_MSG_ID_COMMAND_INT,
        m.MAVLINK_MSG_ID_SET_MODE,
        m.MAVLINK_MSG_ID_PARAM_SET,
        m.MAVLINK_MSG_ID_PARAM_REQUEST_READ,
        m.MAVLINK_MSG_ID_PARAM_REQUEST_LIST,
        m.MAVLINK_MSG_ID_MISSION_COUNT,
        m.MAVLINK_MSG_ID_MISSION_ITEM_INT,
        m.MAVLINK_MSG_ID_MISSION_ITEM,
        m.MAVLINK_MSG_ID_MISSION_REQUEST_LIST,
        m.MAVLINK_MSG_ID_MISSION_REQUEST_INT,
        m.MAVLINK_MSG_ID_MISSION_REQUEST,
        m.MAVLINK_MSG_ID_MISSION_CLEAR_ALL,
        m.MAVLINK_MSG_ID_MISSION_SET_CURRENT,
        m.MAVLINK_MSG_ID_MISSION_ACK,
        m.MAVLINK_MSG_ID_SET_POSITION_TARGET_LOCAL_NED,
        m.MAVLINK_MSG_ID_SET_POSITION_TARGET_GLOBAL_INT,
        m.MAVLINK_MSG_ID_REQUEST_DATA_STREAM,
        m.MAVLINK_MSG_ID_SETUP_SIGNING,
        m.MAVLINK_MSG_ID_HEARTBEAT,
        m.MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL,
    )
]


class RandomSource:
    def __init__(self, seed: int) -> None:
        self.r = random.Random(seed)

    def below(self, n: int) -> int:
        return self.r.randrange(n) if n > 0 else 0

    def int_in(self, lo: int, hi: int) -> int:
        return self.r.randint(lo, hi)

    def unit(self) -> float:
        return self.r.random()


class ByteSource:
    """Choices read from a byte string; when it runs out every choice is 0."""

    def __init__(self, data: bytes) -> None:
        self.data, self.i = data, 0

    def _take(self, n: int) -> int:
        chunk = self.data[self.i : self.i + n]
        self.i += n
        return int.from_bytes(chunk.ljust(n, b"\0"), "little")

    @property
    def exhausted(self) -> bool:
        return self.i >= len(self.data)

    def below(self, n: int) -> int:
        if n <= 1:
            return 0
        return self._take(1 if n <= 256 else 2 if n <= 65536 else 4) % n

    def int_in(self, lo: int, hi: int) -> int:
        span = hi - lo + 1
        nbytes = max(1, (span.bit_length() + 7) // 8)
        return lo + self._take(nbytes) % span

    def unit(self) -> float:
        return self._take(2) / 65536.0


# Position and velocity targets: every small value (0, -1, -2 m or m/s) is a valid target
# that steers, so their floats come from the absurd values only.
ABSURD_FLOATS = (math.nan, math.inf, -math.inf, 3.4028235e38, -3.4028235e38, 1e38, -1e38, 1e9, -1e9, 1e6, -1e6)
TARGET_MESSAGES = {
    m.MAVLINK_MSG_ID_SET_POSITION_TARGET_LOCAL_NED,
    m.MAVLINK_MSG_ID_SET_POSITION_TARGET_GLOBAL_INT,
    m.MAVLINK_MSG_ID_SET_ATTITUDE_TARGET,
}


def draw_float(src, absurd: bool = False) -> float:
    if absurd:
        return ABSURD_FLOATS[src.below(len(ABSURD_FLOATS))]
    k = src.below(4)
    if k < 3:
        return NASTY_FLOATS[src.below(len(NASTY_FLOATS))]
    v = (src.unit() * 2 - 1) * 10 ** (5 + src.below(34))  # huge magnitudes, 1e4..1e38, either sign
    return struct.unpack("<f", struct.pack("<f", v))[0]


def draw_int(src, ftype: str, field: str, sysid: int, pilot_axis: bool = False) -> int:
    lo, hi = INT_RANGES[ftype]
    if field == "target_system":
        return (sysid, sysid, 0, src.int_in(lo, hi))[src.below(4)]
    if field == "target_component":
        return (1, 0, src.int_in(lo, hi))[src.below(3)]
    if pilot_axis:  # MANUAL_CONTROL sticks: only unused (INT16_MAX) or absurd values
        return (hi, lo, hi - 1, 1001, -1001, src.int_in(1001, hi), src.int_in(lo, -1001))[src.below(7)]
    if field == "custom_mode":  # never a real mode number: a valid mode change steers
        return (hi, hi - 1, src.int_in(1000, hi))[src.below(3)]
    k = src.below(5)
    return (lo, hi, 0, lo + 1 if lo < 0 else hi - 1, src.int_in(lo, hi))[k]


def draw_message(src, cls=None, sysid: int = 1, commands=FUZZ_COMMANDS):
    """One message of class `cls` (or a drawn one) with drawn field values."""
    if cls is None:
        pool = FOCUS if src.below(3) == 0 else MESSAGE_CLASSES
        cls = pool[src.below(len(pool))]
    args = []
    for name, ftype in zip(cls.fieldnames, cls.fieldtypes):
        alen = cls.array_lengths[cls.ordered_fieldnames.index(name)]
        if ftype == "char":
            n = src.below(alen + 1) if alen else 1
            args.append(bytes(src.int_in(1, 255) for _ in range(n)))
        elif ftype in ("float", "double"):
            absurd = cls.id in TARGET_MESSAGES
            args.append([draw_float(src, absurd) for _ in range(alen)] if alen else draw_float(src, absurd))
        elif alen:
            args.append([draw_int(src, ftype, name, sysid) for _ in range(alen)])
        elif name == "command" and cls.__name__ in ("MAVLink_command_long_message", "MAVLink_command_int_message"):
            args.append(commands[src.below(len(commands))] if src.below(4) else src.int_in(0, 0xFFFF))
        else:
            axis = cls is m.MAVLink_manual_control_message and name in ("x", "y", "z", "r")
            args.append(draw_int(src, ftype, name, sysid, axis))
    return cls(*args)


def addressed(msg, sysid: int = 1, compid: int = 1) -> bool:
    ts, tc = getattr(msg, "target_system", None), getattr(msg, "target_component", None)
    return ts in (None, 0, sysid) and tc in (None, 0, compid)
