"""DroneCAN (UAVCAN v0) encoding and decoding of actuator outputs.

Messages are built from the ``dronecan`` package's DSDL definitions and split into CAN
frames by its transfer framing (:class:`dronecan.transport.Transfer`); reassembly uses its
:class:`dronecan.transport.TransferManager`. Nothing here packs bits by hand.

Data types (all broadcast messages, 29-bit CAN ids):

==================================  =====  ========  ====================================
type                                DTID   priority  channel scaling
==================================  =====  ========  ====================================
uavcan.equipment.esc.RawCommand     1030   7         int14 cmd = trunc(8191 * thrust 0..1)
uavcan.equipment.actuator.ArrayCommand 1010 8        float16 command_value -1..1, UNITLESS
uavcan.protocol.NodeStatus          341    31        uptime_sec, health, mode, vendor code
==================================  =====  ========  ====================================

Priorities are ArduPilot's (AP_DroneCAN): ESC commands at CANARD_TRANSFER_PRIORITY_HIGH - 1,
actuator commands at HIGH, NodeStatus at LOWEST. Actuator ids are 1-based (servo index + 1),
as ArduPilot numbers them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import dronecan
from dronecan import transport

RAW_COMMAND = dronecan.uavcan.equipment.esc.RawCommand
ARRAY_COMMAND = dronecan.uavcan.equipment.actuator.ArrayCommand
ACTUATOR_COMMAND = dronecan.uavcan.equipment.actuator.Command
NODE_STATUS = dronecan.uavcan.protocol.NodeStatus

RAW_COMMAND_DTID = RAW_COMMAND.default_dtid  # 1030
ARRAY_COMMAND_DTID = ARRAY_COMMAND.default_dtid  # 1010
NODE_STATUS_DTID = NODE_STATUS.default_dtid  # 341

PRIORITY_ESC = 7  # CANARD_TRANSFER_PRIORITY_HIGH - 1
PRIORITY_ACTUATOR = 8  # CANARD_TRANSFER_PRIORITY_HIGH
PRIORITY_NODE_STATUS = 31  # CANARD_TRANSFER_PRIORITY_LOWEST

ESC_CMD_MAX = (1 << 13) - 1  # 8191: full thrust of a non-reversible ESC
MAX_ESCS = 20  # int14[<=20] cmd
MAX_ACTUATORS_PER_MESSAGE = 15  # Command[<=15] commands
MAX_ACTUATOR_ID = 255

_NS = NODE_STATUS()
HEALTH_OK = _NS.HEALTH_OK
HEALTH_WARNING = _NS.HEALTH_WARNING
HEALTH_ERROR = _NS.HEALTH_ERROR
HEALTH_CRITICAL = _NS.HEALTH_CRITICAL
MODE_OPERATIONAL = _NS.MODE_OPERATIONAL
MODE_INITIALIZATION = _NS.MODE_INITIALIZATION
COMMAND_TYPE_UNITLESS = ACTUATOR_COMMAND().COMMAND_TYPE_UNITLESS
del _NS

HEALTH_NAMES = {HEALTH_OK: "OK", HEALTH_WARNING: "WARNING", HEALTH_ERROR: "ERROR", HEALTH_CRITICAL: "CRITICAL"}
MODE_NAMES = {0: "OPERATIONAL", 1: "INITIALIZATION", 2: "MAINTENANCE", 3: "SOFTWARE_UPDATE", 7: "OFFLINE"}

CAN_FRAME_MAX_DATA = 8
CAN_EXT_ID_MASK = 0x1FFFFFFF


class EncodingError(ValueError):
    """A value cannot be encoded (not finite, too many channels, bad node id or actuator id)."""


class DecodeError(Exception):
    """Base class of the errors :func:`decode_transfer` raises."""


class MalformedTransferError(DecodeError):
    """Frames that are not a valid DroneCAN transfer (tail bytes, toggle, CRC, payload)."""


class UnknownDataTypeError(DecodeError):
    """A well-formed transfer of a data type id that dronecan's DSDL set does not define."""


class Frame(NamedTuple):
    """One classic CAN frame of a DroneCAN transfer: 29-bit id and up to 8 data bytes."""

    can_id: int
    data: bytes


class TailByte(NamedTuple):
    """The fields of a DroneCAN tail byte (the last data byte of every frame)."""

    start_of_transfer: bool
    end_of_transfer: bool
    toggle: bool
    transfer_id: int


def tail_byte(data: bytes) -> TailByte:
    """Split the tail byte of a frame's data into its fields."""
    if not data:
        raise MalformedTransferError("empty frame: a DroneCAN frame ends with a tail byte")
    t = data[-1]
    return TailByte(bool(t & 0x80), bool(t & 0x40), bool(t & 0x20), t & 0x1F)


def validate_node_id(node_id: int) -> int:
    """Return ``node_id`` if it is a DroneCAN node id (1..127), else raise EncodingError."""
    if isinstance(node_id, bool) or not isinstance(node_id, int) or not 1 <= node_id <= 127:
        raise EncodingError(f"DroneCAN node id must be an integer 1..127, got {node_id!r}")
    return node_id


# -- scaling ----------------------------------------------------------------------------------


def _finite(value: float, what: str) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise EncodingError(f"{what} is {value!r}, not finite: only finite values can be encoded")
    return v


def esc_raw_from_thrust(thrust: float) -> int:
    """ESC RawCommand value of a thrust fraction, as ArduPilot scales a non-reversible ESC:
    trunc(8191 * thrust), thrust clamped to 0..1."""
    t = min(max(_finite(thrust, "ESC thrust"), 0.0), 1.0)
    return int(ESC_CMD_MAX * t)


def thrust_from_esc_raw(raw: int) -> float:
    """Thrust fraction of an ESC RawCommand value (negative values are reverse thrust)."""
    return raw / ESC_CMD_MAX


# -- messages ---------------------------------------------------------------------------------


def raw_command(thrusts: Sequence[float]):
    """uavcan.equipment.esc.RawCommand for motor thrust fractions (output-channel order)."""
    if len(thrusts) > MAX_ESCS:
        raise EncodingError(f"RawCommand holds at most {MAX_ESCS} ESCs, got {len(thrusts)}")
    return RAW_COMMAND(cmd=[esc_raw_from_thrust(_finite(t, f"motor {i + 1} thrust")) for i, t in enumerate(thrusts)])


def array_commands(values: Sequence[float], first_actuator_id: int = 1) -> list:
    """uavcan.equipment.actuator.ArrayCommand messages (15 actuators each, as ArduPilot
    splits them) for servo commands -1..1 (clamped), with actuator ids counted from
    ``first_actuator_id``; command type UNITLESS."""
    last_id = first_actuator_id + len(values) - 1
    if first_actuator_id < 0 or last_id > MAX_ACTUATOR_ID:
        raise EncodingError(f"actuator ids {first_actuator_id}..{last_id} do not fit 0..{MAX_ACTUATOR_ID}")
    commands = []
    for i, v in enumerate(values):
        value = min(max(_finite(v, f"servo {i + 1} command"), -1.0), 1.0)
        commands.append(
            ACTUATOR_COMMAND(actuator_id=first_actuator_id + i, command_type=COMMAND_TYPE_UNITLESS, command_value=value)
        )
    step = MAX_ACTUATORS_PER_MESSAGE
    return [ARRAY_COMMAND(commands=commands[i : i + step]) for i in range(0, len(commands), step)]


def sparse_array_commands(values: dict[int, float]) -> list:
    """ArrayCommand messages for actuators with the given ids (id -> command -1..1), 15 per
    message: the mission's servo and relay outputs, which are not a contiguous block."""
    commands = []
    for aid in sorted(values):
        if not 0 <= aid <= MAX_ACTUATOR_ID:
            raise EncodingError(f"actuator id {aid} does not fit 0..{MAX_ACTUATOR_ID}")
        value = min(max(_finite(values[aid], f"actuator {aid} command"), -1.0), 1.0)
        commands.append(ACTUATOR_COMMAND(actuator_id=aid, command_type=COMMAND_TYPE_UNITLESS, command_value=value))
    step = MAX_ACTUATORS_PER_MESSAGE
    return [ARRAY_COMMAND(commands=commands[i : i + step]) for i in range(0, len(commands), step)]


def node_status(
    uptime_sec: int, health: int = HEALTH_OK, mode: int = MODE_OPERATIONAL, vendor_specific_status_code: int = 0
):
    """uavcan.protocol.NodeStatus."""
    if health not in HEALTH_NAMES:
        raise EncodingError(f"NodeStatus health must be 0..3, got {health!r}")
    if not 0 <= vendor_specific_status_code <= 0xFFFF:
        raise EncodingError(f"vendor_specific_status_code must be 0..65535, got {vendor_specific_status_code!r}")
    return NODE_STATUS(
        uptime_sec=max(0, int(uptime_sec)),
        health=health,
        mode=mode,
        sub_mode=0,
        vendor_specific_status_code=int(vendor_specific_status_code),
    )


# -- framing ----------------------------------------------------------------------------------


class TransferEncoder:
    """Broadcast transfers from one node: DSDL message -> CAN frames, with a transfer id per
    data type that increments mod 32 on every transfer (as libcanard does)."""

    def __init__(self, node_id: int = 10) -> None:
        self._node_id = validate_node_id(node_id)
        self._transfer_ids: dict[int, int] = {}

    @property
    def node_id(self) -> int:
        return self._node_id

    @node_id.setter
    def node_id(self, value: int) -> None:
        self._node_id = validate_node_id(value)

    def next_transfer_id(self, data_type_id: int) -> int:
        """The transfer id the next transfer of ``data_type_id`` will carry."""
        return self._transfer_ids.get(data_type_id, 0)

    def encode(self, message, priority: int) -> list[Frame]:
        """Frames of one broadcast transfer of ``message``; consumes a transfer id."""
        if not 0 <= priority <= 31:
            raise EncodingError(f"transfer priority must be 0..31, got {priority!r}")
        dtid = dronecan.get_dronecan_data_type(message).default_dtid
        tid = self._transfer_ids.get(dtid, 0)
        frames = frames_of(message, self._node_id, tid, priority)
        self._transfer_ids[dtid] = (tid + 1) & 0x1F
        return frames


def frames_of(message, node_id: int, transfer_id: int, priority: int) -> list[Frame]:
    """Frames of a broadcast transfer (dronecan's Transfer.to_frames: tail bytes, toggle and,
    for multi-frame transfers, the transfer CRC seeded with the data type signature)."""
    t = transport.Transfer(
        payload=message,
        source_node_id=node_id,
        transfer_id=transfer_id & 0x1F,
        transfer_priority=priority,
        service_not_message=False,
    )
    return [Frame(f.message_id, bytes(f.bytes)) for f in t.to_frames()]


def frame_bits(data_len: int) -> int:
    """Worst-case bits on the wire of one classic CAN 2.0B extended data frame.

    SOF 1 + id 11 + SRR 1 + IDE 1 + id 18 + RTR 1 + r1 r0 2 + DLC 4 + data 8n + CRC 15 are
    bit-stuffed (54 + 8n bits, at most one stuff bit per 4 after the first); CRC delimiter 1,
    ACK 2, EOF 7 and the 3-bit intermission are not: 67 + 8n + floor((53 + 8n) / 4).
    8 data bytes -> 160 bits, i.e. 160 us at 1 Mbit/s.
    """
    if not 0 <= data_len <= CAN_FRAME_MAX_DATA:
        raise ValueError(f"classic CAN frames carry 0..8 data bytes, got {data_len}")
    stuffed = 54 + 8 * data_len
    return 67 + 8 * data_len + (stuffed - 1) // 4


def transfer_bits(frames: Iterable[Frame]) -> int:
    """Worst-case bits on the wire of a transfer's frames (see :func:`frame_bits`)."""
    return sum(frame_bits(len(f.data)) for f in frames)


# -- decoding ---------------------------------------------------------------------------------


def to_python(value: Any) -> Any:
    """A decoded DSDL value as plain Python: dicts for compounds, lists for arrays (str for
    string-like uint8 arrays), numbers for primitives."""
    if isinstance(value, transport.CompoundValue):
        fields = transport.get_fields(value)
        if transport.is_union(value):
            name = transport.get_active_union_field(value) or next(iter(fields))
            return {name: to_python(getattr(value, name))}
        return {name: to_python(getattr(value, name)) for name in fields if not name.startswith("_void_")}
    if isinstance(value, transport.ArrayValue):
        if value._type.is_string_like:  # noqa: SLF001 - dronecan exposes array types only this way
            try:
                return value.decode()
            except UnicodeDecodeError:
                return bytes(value.to_bytes())
        return [to_python(v) for v in value]
    return value


@dataclass(frozen=True)
class DecodedTransfer:
    """A reassembled, CRC-checked DroneCAN transfer and its decoded message."""

    data_type: str  # full DSDL name, e.g. uavcan.equipment.esc.RawCommand
    data_type_id: int
    source_node: int  # 0 for anonymous transfers
    transfer_id: int
    priority: int
    timestamp: float | None  # of the first frame (bus time, seconds)
    frame_count: int
    service: bool
    dest_node: int | None
    values: dict = field(repr=False, hash=False)  # the message as plain Python (see to_python)
    message: Any = field(repr=False, compare=False)  # the dronecan CompoundValue

    @property
    def short_type(self) -> str:
        """The data type name without its namespace, e.g. RawCommand."""
        return self.data_type.rpartition(".")[2]

    @property
    def esc_raw(self) -> tuple[int, ...]:
        """RawCommand: the per-ESC int14 values (empty for other types)."""
        return tuple(self.values.get("cmd", ())) if self.data_type_id == RAW_COMMAND_DTID else ()

    @property
    def esc_thrust(self) -> tuple[float, ...]:
        """RawCommand: the per-ESC thrust fractions."""
        return tuple(thrust_from_esc_raw(r) for r in self.esc_raw)

    @property
    def actuators(self) -> tuple[tuple[int, int, float], ...]:
        """ArrayCommand: (actuator_id, command_type, command_value) per command."""
        if self.data_type_id != ARRAY_COMMAND_DTID:
            return ()
        return tuple((c["actuator_id"], c["command_type"], c["command_value"]) for c in self.values["commands"])


def _kind(service: bool) -> int:
    return dronecan.dsdl.CompoundType.KIND_SERVICE if service else dronecan.dsdl.CompoundType.KIND_MESSAGE


def _header(can_id: int) -> transport.Transfer:
    t = transport.Transfer()
    t.message_id = can_id  # the setter splits priority, service flag, ids
    return t


def decode_transfer(frames: Sequence[transport.Frame]) -> DecodedTransfer:
    """Decode the frames of one transfer (in order; dronecan Frame objects).

    Checks the tail bytes (start, end, toggle, one transfer id) and, for multi-frame
    transfers, the CRC. Raises UnknownDataTypeError for a data type id dronecan does not
    know and MalformedTransferError for anything else that is wrong.
    """
    if not frames:
        raise MalformedTransferError("no frames to decode")
    head = _header(frames[0].message_id)
    key = (head.data_type_id, _kind(head.service_not_message))
    if key not in dronecan.DATATYPES:
        what = "service" if head.service_not_message else "message"
        raise UnknownDataTypeError(
            f"unknown DroneCAN {what} type id {head.data_type_id} from node {head.source_node_id}"
        )
    t = transport.Transfer()
    try:
        t.from_frames(list(frames))
    except transport.TransferError as exc:
        raise MalformedTransferError(
            f"bad {dronecan.DATATYPES[key].full_name} transfer from node {head.source_node_id}: {exc}"
        ) from None
    except (ValueError, IndexError) as exc:
        raise MalformedTransferError(
            f"bad {dronecan.DATATYPES[key].full_name} payload from node {head.source_node_id}: {exc}"
        ) from None
    dtype = dronecan.DATATYPES[key]
    return DecodedTransfer(
        data_type=dtype.full_name,
        data_type_id=t.data_type_id,
        source_node=t.source_node_id,
        transfer_id=t.transfer_id,
        priority=t.transfer_priority,
        timestamp=frames[0].ts_monotonic,
        frame_count=len(frames),
        service=t.service_not_message,
        dest_node=t.dest_node_id if t.service_not_message else None,
        values=to_python(t.payload),
        message=t.payload,
    )


def check_frame(
    can_id: int, data: bytes, *, extended: bool = True, remote: bool = False, error: bool = False, fd: bool = False
) -> str | None:
    """Why a received CAN frame cannot be part of a DroneCAN (classic CAN) transfer, or None."""
    if error:
        return "CAN error frame"
    if remote:
        return f"remote frame 0x{can_id:X}"
    if not extended:
        return f"11-bit frame 0x{can_id:03X} (DroneCAN uses 29-bit ids)"
    if fd:
        return f"CAN FD frame 0x{can_id:08X} (only classic CAN is decoded)"
    if not data:
        return f"frame 0x{can_id:08X} without data (no tail byte)"
    if len(data) > CAN_FRAME_MAX_DATA:
        return f"frame 0x{can_id:08X} with {len(data)} data bytes"
    if not 0 <= can_id <= CAN_EXT_ID_MASK:
        return f"id 0x{can_id:X} does not fit 29 bits"
    return None


class TransferDecoder:
    """Streaming reassembly of DroneCAN transfers from received frames; never raises on bad
    input: problems are counted (``malformed``, ``unknown_type``, ``orphans``) and the last
    one is described in ``last_problem``.

    Incomplete transfers are dropped after ``timeout_s`` wall seconds without a frame.
    """

    def __init__(self, timeout_s: float = 1.0) -> None:
        self.timeout_s = timeout_s
        self._tm = transport.TransferManager()
        self._last_prune = time.monotonic()
        self.frames = 0
        self.transfers = 0
        self.malformed = 0
        self.unknown_type = 0
        self.orphans = 0
        self.last_problem = ""

    def feed_message(self, msg) -> DecodedTransfer | None:
        """feed() one python-can Message (its id, data, flags and timestamp)."""
        return self.feed(
            msg.arbitration_id,
            bytes(msg.data),
            extended=msg.is_extended_id,
            timestamp=msg.timestamp,
            remote=msg.is_remote_frame,
            error=msg.is_error_frame,
            fd=msg.is_fd,
        )

    def feed(
        self,
        can_id: int,
        data: bytes,
        *,
        extended: bool = True,
        timestamp: float | None = None,
        remote: bool = False,
        error: bool = False,
        fd: bool = False,
    ) -> DecodedTransfer | None:
        """Add one received frame; returns the transfer it completes, else None."""
        self.frames += 1
        problem = check_frame(can_id, data, extended=extended, remote=remote, error=error, fd=fd)
        if problem:
            self.malformed += 1
            self.last_problem = problem
            return None
        self._prune()
        frame = transport.Frame(can_id, data, ts_monotonic=timestamp, ts_real=timestamp)
        if not frame.start_of_transfer and frame.transfer_key not in self._tm.active_transfers:
            self.orphans += 1
            self.last_problem = f"frame 0x{can_id:08X} continues a transfer whose start was not received"
            return None
        frames = self._tm.receive_frame(frame)
        if not frames:
            return None
        try:
            decoded = decode_transfer(frames)
        except UnknownDataTypeError as exc:
            self.unknown_type += 1
            self.last_problem = str(exc)
            return None
        except MalformedTransferError as exc:
            self.malformed += 1
            self.last_problem = str(exc)
            return None
        self.transfers += 1
        return decoded

    def _prune(self) -> None:
        # dronecan's remove_inactive_transfers deletes while iterating; prune here instead.
        now = time.monotonic()
        if now - self._last_prune < self.timeout_s:
            return
        self._last_prune = now
        stamps = self._tm.active_transfer_timestamps
        for key in [k for k, t in stamps.items() if now - t > self.timeout_s]:
            self._tm.active_transfers.pop(key, None)
            stamps.pop(key, None)


def decode_frames(frames: Iterable[Frame], timestamp: float | None = None) -> list[DecodedTransfer]:
    """Decode a sequence of frames (e.g. from :meth:`TransferEncoder.encode`); raises the
    DecodeError of the first bad transfer, or MalformedTransferError for a frame that cannot
    be DroneCAN or leftover frames of an unfinished transfer."""
    tm = transport.TransferManager()
    out = []
    for f in frames:
        problem = check_frame(f.can_id, f.data)
        if problem:
            raise MalformedTransferError(problem)
        frame = transport.Frame(f.can_id, f.data, ts_monotonic=timestamp, ts_real=timestamp)
        if not frame.start_of_transfer and frame.transfer_key not in tm.active_transfers:
            raise MalformedTransferError(f"frame 0x{f.can_id:08X} continues a transfer that did not start")
        done = tm.receive_frame(frame)
        if done:
            out.append(decode_transfer(done))
    if tm.active_transfers:
        raise MalformedTransferError(f"{len(tm.active_transfers)} transfer(s) not finished (no end-of-transfer frame)")
    return out
