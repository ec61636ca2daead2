"""can-monitor: decode the vehicle's DroneCAN actuator mirror.

Buses: ``virtual:NAME`` (python-can virtual channel; this process only, for tests),
``slcan:DEVICE`` (e.g. the pty the vehicle's ``slcan-pty:`` bus prints), ``socketcan:IFACE``
and ``mavcan:URL`` (CAN over MAVLink: MAV_CMD_CAN_FORWARD once a second, CAN_FRAME back).

One line per second of bus time (frame timestamps: simulated time on a virtual bus, wall
time otherwise) with each (data type, node): its transfer rate and latest values: ESC raw
0..8191 and thrust fraction, actuator commands, NodeStatus. With no frames for a wall
second, a "no DroneCAN frames" line. ``--csv FILE`` adds one row per channel value of every
transfer: ``time_s,type,node,transfer_id,channel,raw,value`` (``-`` writes the CSV to
standard output instead of the lines).
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TextIO

import can
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from autopilot.can_mirror import encoding as enc
from autopilot.can_mirror.buses import BusUnavailableError, UnknownBusSpecError, open_bus

os.environ["MAVLINK20"] = "1"  # CAN_FRAME (id 386) exists in MAVLink 2 only

Output = Callable[[str], None]

MONITOR_SPECS = "virtual:NAME, slcan:DEVICE, socketcan:IFACE or mavcan:URL"
CSV_COLUMNS = ("time_s", "type", "node", "transfer_id", "channel", "raw", "value")
MAV_CMD_CAN_FORWARD = mavlink.MAV_CMD_CAN_FORWARD
MAV_COMP_ID_MAVCAN = mavlink.MAV_COMP_ID_MAVCAN
CAN_FRAME_EXTENDED_FLAG = 1 << 31


# -- CAN over MAVLink ---------------------------------------------------------------------------


class MavCanBus(can.BusABC):
    """CAN frames of a vehicle's CAN bus forwarded over MAVLink, as ArduPilot does it.

    Every second it sends COMMAND_LONG MAV_CMD_CAN_FORWARD (param1 = ``bus_number``, 1-based;
    0 would stop forwarding) to ``target_system``/``target_component``, and receives the
    CAN_FRAME messages that vehicle addresses to us (our source ids, or 0) for that bus
    (``bus`` field = bus_number - 1); bit 31 of their id marks a 29-bit id. The first
    HEARTBEAT of the vehicle triggers a request at once (a ``udpin`` link has no return
    address before it).
    """

    FORWARD_PERIOD_S = 1.0

    def __init__(
        self,
        url: str,
        *,
        bus_number: int = 1,
        target_system: int = 1,
        target_component: int = 1,
        source_system: int = 255,
        source_component: int = MAV_COMP_ID_MAVCAN,
        signing_key: bytes | None = None,
        **kwargs,
    ) -> None:
        from pymavlink import mavutil

        from gcs_tools.signing import use_key

        if not 1 <= bus_number <= 255:
            raise UnknownBusSpecError(f"mavcan bus number must be 1..255, got {bus_number!r}")
        try:
            self._conn = mavutil.mavlink_connection(
                url, source_system=source_system, source_component=source_component, dialect="ardupilotmega"
            )
        except (OSError, ValueError) as exc:
            raise BusUnavailableError(f"CAN bus 'mavcan:{url}': cannot open the MAVLink connection: {exc}") from exc
        use_key(self._conn, signing_key)  # MAV_CMD_CAN_FORWARD signed, only signed CAN_FRAMEs taken
        self.url = url
        self.bus_number = bus_number
        self.target_system = target_system
        self.target_component = target_component
        self.source_system = source_system
        self.source_component = source_component
        self.ignored = 0  # CAN_FRAMEs of other vehicles, buses or receivers
        self.forward_requests = 0
        self._last_forward = -math.inf
        self._heard = False
        self.channel_info = f"CAN over MAVLink {url} bus {bus_number}"
        super().__init__(channel=url, **kwargs)

    def request_forwarding(self) -> None:
        """Ask the vehicle (again) to forward its CAN bus to us."""
        self._last_forward = time.monotonic()
        self.forward_requests += 1
        self._conn.mav.command_long_send(
            self.target_system, self.target_component, MAV_CMD_CAN_FORWARD, 0, self.bus_number, 0, 0, 0, 0, 0, 0
        )

    def _recv_internal(self, timeout: float | None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            now = time.monotonic()
            if now - self._last_forward >= self.FORWARD_PERIOD_S:
                self.request_forwarding()
            wait = 0.1 if deadline is None else max(0.0, min(0.1, deadline - now))
            m = self._conn.recv_match(type=["CAN_FRAME", "HEARTBEAT"], blocking=wait > 0, timeout=wait)
            if m is not None and m.get_type() == "HEARTBEAT":
                if not self._heard and m.get_srcSystem() == self.target_system:
                    self._heard = True  # the link now has a return address: ask at once
                    self.request_forwarding()
            elif m is not None:
                self._heard = True
                msg = self._message(m)
                if msg is not None:
                    return msg, False
            elif deadline is not None and time.monotonic() >= deadline:
                return None, False

    def _message(self, m) -> can.Message | None:
        if (
            m.get_srcSystem() != self.target_system
            or m.bus != self.bus_number - 1
            or m.target_system not in (0, self.source_system)
            or m.target_component not in (0, self.source_component)
        ):
            self.ignored += 1
            return None
        length = min(int(m.len), 8)
        return can.Message(
            arbitration_id=m.id & enc.CAN_EXT_ID_MASK,
            is_extended_id=bool(m.id & CAN_FRAME_EXTENDED_FLAG),
            data=bytes(m.data[:length]),
            timestamp=getattr(m, "_timestamp", time.time()),
        )

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Transmit ``msg`` on the vehicle's bus with CAN_FRAME."""
        can_id = msg.arbitration_id | (CAN_FRAME_EXTENDED_FLAG if msg.is_extended_id else 0)
        data = bytes(msg.data).ljust(8, b"\0")
        try:
            self._conn.mav.can_frame_send(
                self.target_system, self.target_component, self.bus_number - 1, len(msg.data), can_id, data
            )
        except OSError as exc:
            raise can.CanOperationError(f"{self.channel_info}: send failed: {exc}") from exc

    def shutdown(self) -> None:
        if self._is_shutdown:
            return
        super().shutdown()
        self._conn.close()


def open_monitor_bus(spec: str, *, mavcan_bus: int = 1, signing_key: bytes | None = None, **mavcan_ids) -> can.BusABC:
    """Open a bus for the monitor (mavcan_ids: MavCanBus's target/source ids and their defaults);
    raises autopilot.can_mirror.CanBusError. A signing key is for mavcan: only (the other kinds
    carry no MAVLink): UnknownBusSpecError there."""
    kind, _, arg = spec.partition(":")
    if signing_key is not None and kind != "mavcan":
        raise UnknownBusSpecError(f"--signing-key signs MAVLink: it applies to a mavcan:URL bus only, not to {spec!r}")
    if kind == "mavcan":
        if not arg:
            raise UnknownBusSpecError(f"CAN bus spec {spec!r} needs a pymavlink URL: mavcan:URL")
        return MavCanBus(arg, bus_number=mavcan_bus, signing_key=signing_key, **mavcan_ids)
    if kind in ("virtual", "slcan", "socketcan"):
        return open_bus(spec)
    raise UnknownBusSpecError(f"can-monitor cannot use CAN bus spec {spec!r}: use {MONITOR_SPECS}")


# -- decoding and reporting ---------------------------------------------------------------------


@dataclass
class _Stream:
    """The transfers of one (data type, node) in the current window."""

    count: int = 0
    last: enc.DecodedTransfer | None = None
    actuators: dict = field(default_factory=dict)  # ArrayCommand: id -> latest value


@dataclass
class CanMonitorResult:
    lines: int = 0
    transfers: int = 0
    by_type: dict = field(default_factory=dict)  # full type name -> transfers
    csv_rows: int = 0
    malformed: int = 0
    unknown_type: int = 0
    orphans: int = 0


def channel_rows(t: enc.DecodedTransfer) -> list[tuple[str, object, object]]:
    """(channel, raw, value) of a transfer: ESC raw and thrust fraction, actuator command,
    NodeStatus fields; one empty channel for other types."""
    if t.data_type_id == enc.RAW_COMMAND_DTID:
        return [(f"esc{i + 1}", raw, round(enc.thrust_from_esc_raw(raw), 6)) for i, raw in enumerate(t.esc_raw)]
    if t.data_type_id == enc.ARRAY_COMMAND_DTID:
        return [(f"actuator{aid}", value, value) for aid, _kind, value in t.actuators]
    if t.data_type_id == enc.NODE_STATUS_DTID:
        v = t.values
        return [(name, v[name], v[name]) for name in ("uptime_sec", "health", "mode", "vendor_specific_status_code")]
    return [("", "", "")]


def _describe(t: enc.DecodedTransfer, stream: _Stream, rate: str) -> str:
    head = f"{t.short_type} n{t.source_node} {rate}"
    if t.data_type_id == enc.RAW_COMMAND_DTID:
        raws = " ".join(str(r) for r in t.esc_raw)
        thrusts = " ".join(f"{x:.3f}" for x in t.esc_thrust)
        return f"{head} esc {raws} ({thrusts})"
    if t.data_type_id == enc.ARRAY_COMMAND_DTID:
        acts = " ".join(f"{aid}:{v:+.3f}" for aid, v in sorted(stream.actuators.items()))
        return f"{head} act {acts}"
    if t.data_type_id == enc.NODE_STATUS_DTID:
        v = t.values
        return (
            f"{head} up {v['uptime_sec']}s {enc.HEALTH_NAMES.get(v['health'], v['health'])} "
            f"{enc.MODE_NAMES.get(v['mode'], v['mode'])} vendor {v['vendor_specific_status_code']}"
        )
    return head


WALL_CLOCK_EPOCH_S = 1e9  # frame timestamps past this are wall-clock time, not simulated time


def _stamp(ts: float) -> str:
    """Bus time for a line: simulated seconds, or the local wall-clock time of day."""
    if ts >= WALL_CLOCK_EPOCH_S:
        return time.strftime("%H:%M:%S", time.localtime(ts)) + f".{int(ts % 1 * 1000):03d}"
    return f"t {ts:.3f} s"


_ORDER = {enc.RAW_COMMAND_DTID: 0, enc.ARRAY_COMMAND_DTID: 1, enc.NODE_STATUS_DTID: 2}  # line order


class _Report:
    def __init__(self, out: Output, decoder: enc.TransferDecoder, quiet: bool) -> None:
        self.out = out
        self.decoder = decoder
        self.quiet = quiet
        self.streams: dict[tuple[int, int, str, int], _Stream] = {}
        self.window_start: float | None = None
        self.lines = 0
        self._problems = 0

    def add(self, t: enc.DecodedTransfer) -> None:
        rank = _ORDER.get(t.data_type_id, len(_ORDER))
        s = self.streams.setdefault((rank, t.data_type_id, t.data_type, t.source_node), _Stream())
        s.count += 1
        s.last = t
        for aid, _kind, value in t.actuators:
            s.actuators[aid] = value

    def line(self, span: float | None = None) -> None:
        """Report the window [window_start, +1 s) (or a partial one of ``span`` seconds)."""
        parts = []
        for key in sorted(self.streams):
            s = self.streams[key]
            if s.last is None:
                continue
            rate = f"{s.count}/s" if span is None else f"{s.count} in {span:.2f}s"
            parts.append(_describe(s.last, s, rate))
            s.count = 0
        d = self.decoder
        problems = d.malformed + d.unknown_type + d.orphans
        if problems != self._problems:
            parts.append(
                f"bad frames: {d.malformed} malformed, {d.unknown_type} unknown type, "
                f"{d.orphans} orphan ({d.last_problem})"
            )
            self._problems = problems
        self.emit(f"{_stamp(self.window_start)}  " + (" | ".join(parts) or "no transfers"))

    def emit(self, text: str) -> None:
        self.lines += 1
        if not self.quiet:
            self.out(text)


def run_can_monitor(
    bus: can.BusABC,
    out: Output,
    *,
    csv_file: TextIO | None = None,
    count: int | None = None,
    duration: float | None = None,
    quiet: bool = False,
    idle_s: float = 1.0,
) -> CanMonitorResult:
    """Decode the DroneCAN transfers on ``bus`` and report them with ``out``, one line per
    second of bus time, until ``count`` lines or ``duration`` wall seconds (both None:
    until interrupted). ``csv_file`` gets one row per channel value; ``quiet`` prints no
    lines (for CSV on standard output)."""
    decoder = enc.TransferDecoder()
    report = _Report(out, decoder, quiet)
    result = CanMonitorResult()
    writer = None
    if csv_file is not None:
        writer = csv.writer(csv_file)
        writer.writerow(CSV_COLUMNS)
    start = time.monotonic()
    end = None if duration is None else start + duration
    last_frame = start
    last_ts: float | None = None

    def done() -> bool:
        return count is not None and report.lines >= count

    while not done():
        now = time.monotonic()
        if end is not None and now >= end:
            break
        msg = bus.recv(timeout=0.1 if end is None else max(0.0, min(0.1, end - now)))
        if msg is None:
            if time.monotonic() - last_frame >= idle_s:
                if report.window_start is not None and last_ts is not None:
                    report.line(span=last_ts - report.window_start)  # flush what the window has
                    report.window_start = None
                else:
                    report.emit(f"no DroneCAN frames for {time.monotonic() - last_frame:.0f} s")
                last_frame = time.monotonic()
            continue
        last_frame = time.monotonic()
        t = decoder.feed_message(msg)
        if t is None:
            continue
        ts = msg.timestamp if t.timestamp is None else t.timestamp
        if report.window_start is None or ts < report.window_start:
            report.window_start = ts
        while ts >= report.window_start + 1.0 and not done():
            report.line()
            report.window_start = ts if ts - report.window_start > 10.0 else report.window_start + 1.0
        if done():
            break
        last_ts = ts
        report.add(t)
        result.transfers += 1
        result.by_type[t.data_type] = result.by_type.get(t.data_type, 0) + 1
        if writer is not None:
            for channel, raw, value in channel_rows(t):
                writer.writerow((f"{ts:.6f}", t.short_type, t.source_node, t.transfer_id, channel, raw, value))
                result.csv_rows += 1
    if (
        not done()
        and report.window_start is not None
        and last_ts is not None
        and any(s.count for s in report.streams.values())
    ):
        report.line(span=max(last_ts - report.window_start, 0.0))
    result.lines = report.lines
    result.malformed, result.unknown_type, result.orphans = decoder.malformed, decoder.unknown_type, decoder.orphans
    return result


def monitor_spec(
    spec: str,
    out: Output,
    *,
    csv_path: str | None = None,
    count: int | None = None,
    duration: float | None = None,
    **bus_options,
) -> CanMonitorResult:
    """Open ``spec`` (see :func:`open_monitor_bus`), run :func:`run_can_monitor`, close the bus."""
    bus = open_monitor_bus(spec, **bus_options)
    try:
        with contextlib.ExitStack() as stack:
            csv_file = None
            if csv_path == "-":
                csv_file = sys.stdout
            elif csv_path:
                csv_file = stack.enter_context(open(csv_path, "w", newline="", encoding="utf-8"))
            return run_can_monitor(bus, out, csv_file=csv_file, count=count, duration=duration, quiet=csv_path == "-")
    finally:
        bus.shutdown()
