"""Telemetry logs (.tlog) in the format pymavlink and MAVProxy write.

Each record is an 8-byte big-endian unsigned timestamp in microseconds followed by
one raw MAVLink 1 or MAVLink 2 packet. :class:`TlogWriter` needs nothing beyond the
standard library (the vehicle uses it to record with simulated timestamps);
:class:`TlogReader` imports pymavlink's generated ardupilotmega parser only when a
file is read.

Why our own reader beside pymavlink's ``mavutil.mavlink_connection(path)``: ours counts
what it skips (``bad_bytes``, ``bad_chunks``, ``unknown``), resynchronises only on a
packet whose CRC checks, and yields unknown message ids on request; mavutil's tlog
reader does none of these and callers (summary, replay, tlogcompare) report them.
tests/unit/test_formats.py reads the reference tlogs with both and checks they agree.
"""

from __future__ import annotations

import math
import os
import struct
import threading
from collections.abc import Iterator
from typing import Any, NamedTuple, Union

from formats.errors import FormatError

PathLike = Union[str, "os.PathLike[str]"]

STAMP = struct.Struct(">Q")
STAMP_BYTES = STAMP.size
MAX_TIMESTAMP_US = 2**64 - 1
MAGIC_V1 = 0xFE
MAGIC_V2 = 0xFD
V1_OVERHEAD = 6 + 2  # header + CRC
V2_OVERHEAD = 10 + 2
V2_SIGNATURE_BYTES = 13
V2_FLAG_SIGNED = 0x01
MAX_PACKET_BYTES = V2_OVERHEAD + 255 + V2_SIGNATURE_BYTES
MAX_RECORD_BYTES = STAMP_BYTES + MAX_PACKET_BYTES


class TlogError(FormatError):
    """Base class for tlog reading and writing failures."""


class TlogFormatError(TlogError, ValueError):
    """A file holds no readable tlog records, or data is not one MAVLink packet."""


def packet_length(data: Any, start: int = 0) -> int | None:
    """Length in bytes of the MAVLink packet starting at ``data[start]`` from its header.

    Returns None if ``data[start]`` is not a MAVLink 1/2 start byte, or -1 if the
    header is cut short (fewer than 3 bytes available).
    """
    if start >= len(data):
        return -1
    magic = data[start]
    if magic == MAGIC_V1:
        if start + 2 > len(data):
            return -1
        return V1_OVERHEAD + data[start + 1]
    if magic == MAGIC_V2:
        if start + 3 > len(data):
            return -1
        signed = data[start + 2] & V2_FLAG_SIGNED
        return V2_OVERHEAD + data[start + 1] + (V2_SIGNATURE_BYTES if signed else 0)
    return None


# -- writing -------------------------------------------------------------------------


class TlogWriter:
    """Append-only tlog writer: ``write(timestamp_us, raw_bytes)`` per MAVLink packet.

    Data reaches the operating system (visible to other readers, kept if the
    process is killed) whenever the timestamps advance ``flush_every_s`` past the
    previous flush, when ``MAX_PENDING_BYTES`` are waiting, and on :meth:`flush`;
    :meth:`close` also fsyncs. Timestamps are whatever clock the caller uses (wall
    or simulated). Thread safe.

    Records wait in the writer's own buffer and go to an unbuffered file in one
    ``write`` call per flush, so what the OS holds always ends on a record
    boundary and a ``kill -9`` leaves only whole records (a buffered file would
    hand over fixed-size chunks and could cut the last one).
    """

    MAX_PENDING_BYTES = 1 << 20

    def __init__(self, path: PathLike, flush_every_s: float = 1.0, *, append: bool = False):
        if not isinstance(flush_every_s, (int, float)) or not math.isfinite(flush_every_s) or flush_every_s < 0:
            raise ValueError(f"flush_every_s must be a non-negative number, got {flush_every_s!r}")
        self.path = os.fspath(path)
        self.flush_every_s = float(flush_every_s)
        self._flush_every_us = int(round(flush_every_s * 1e6))
        self._file = open(self.path, "ab" if append else "wb", buffering=0)
        self._pending = bytearray()
        self._lock = threading.Lock()
        self._last_flush_us: int | None = None
        self.records = 0
        self.last_timestamp_us: int | None = None

    @property
    def closed(self) -> bool:
        return self._file.closed

    def write(self, timestamp_us: int, raw_bytes: bytes | bytearray | memoryview) -> None:
        """Append one record: ``raw_bytes`` must be exactly one MAVLink 1 or 2 packet."""
        if isinstance(timestamp_us, bool) or not isinstance(timestamp_us, int):
            raise TypeError(f"timestamp_us must be an int (microseconds), got {timestamp_us!r}")
        if not 0 <= timestamp_us <= MAX_TIMESTAMP_US:
            raise ValueError(f"timestamp_us must be 0..2**64-1, got {timestamp_us}")
        if not isinstance(raw_bytes, (bytes, bytearray, memoryview)):
            raise TypeError(f"raw_bytes must be bytes-like, got {type(raw_bytes).__name__}")
        packet = bytes(raw_bytes)
        expected = packet_length(packet)
        if expected is None or expected == -1:
            start = f"0x{packet[0]:02x}" if packet else "nothing"
            raise TlogFormatError(
                f"raw_bytes is not a MAVLink packet: starts with {start}, expected 0x{MAGIC_V1:02x} or 0x{MAGIC_V2:02x}"
            )
        if expected != len(packet):
            raise TlogFormatError(
                f"raw_bytes is not one MAVLink packet: its header gives {expected} bytes, got {len(packet)}"
            )
        with self._lock:
            if self._file.closed:
                raise ValueError(f"TlogWriter for {self.path} is closed")
            self._pending += STAMP.pack(timestamp_us)
            self._pending += packet
            self.records += 1
            self.last_timestamp_us = timestamp_us
            last = self._last_flush_us
            if last is None or timestamp_us < last:
                # First record, or the clock went back: count the interval from here.
                self._last_flush_us = last = timestamp_us
            if timestamp_us - last >= self._flush_every_us:
                self._write_pending()
                self._last_flush_us = timestamp_us
            elif len(self._pending) >= self.MAX_PENDING_BYTES:
                self._write_pending()

    def _write_pending(self) -> None:
        """Write the buffered whole records in one call (looping only on a short write)."""
        pending = self._pending
        done = 0
        try:
            while done < len(pending):
                done += self._file.write(pending if done == 0 else bytes(pending[done:]))
        finally:
            del pending[:done]  # on an error, keep what did not reach the file

    def flush(self) -> None:
        """Hand buffered records to the operating system now."""
        with self._lock:
            if not self._file.closed:
                self._write_pending()

    def close(self) -> None:
        """Flush, fsync and close (a second call does nothing)."""
        with self._lock:
            if self._file.closed:
                return
            try:
                self._write_pending()
                os.fsync(self._file.fileno())
            finally:
                self._file.close()

    def __enter__(self) -> TlogWriter:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()


# -- reading -------------------------------------------------------------------------


class TlogRecord(NamedTuple):
    """One record: ``timestamp_us`` and the decoded pymavlink message.

    ``msg._timestamp`` is the same time in seconds and ``msg.get_msgbuf()`` the
    packet bytes exactly as recorded.
    """

    timestamp_us: int
    msg: Any

    @property
    def raw(self) -> bytes:
        return bytes(self.msg.get_msgbuf())


def _dialect():
    from pymavlink.dialects.v20 import ardupilotmega

    return ardupilotmega


class TlogReader:
    """Iterate a tlog as :class:`TlogRecord` ``(timestamp_us, msg)`` tuples.

    MAVLink 1 and 2 packets are decoded with pymavlink's ardupilotmega parser
    (CRC checked). Bytes that do not form a valid record are skipped: the reader
    resynchronises on the next position holding a timestamp and a packet with a
    valid CRC. Counters (reset on each iteration): ``messages``, ``bad_bytes``
    (bytes skipped), ``bad_chunks`` (runs of skipped bytes) and ``unknown``
    (packets of message ids outside the dialect; yielded as pymavlink
    ``MAVLink_unknown`` only with ``include_unknown=True``).
    """

    def __init__(self, path: PathLike, *, include_unknown: bool = False, chunk_size: int = 1 << 16):
        self.path = os.fspath(path)
        self.include_unknown = include_unknown
        self.chunk_size = max(chunk_size, MAX_RECORD_BYTES)
        self.messages = 0
        self.bad_bytes = 0
        self.bad_chunks = 0
        self.unknown = 0

    def __iter__(self) -> Iterator[TlogRecord]:
        dialect = _dialect()
        decoder = dialect.MAVLink(None)
        decode_errors = (dialect.MAVError, struct.error, ValueError, TypeError, IndexError)
        self.messages = self.bad_bytes = self.bad_chunks = self.unknown = 0
        in_bad = False
        with open(self.path, "rb") as fh:
            buf = bytearray()
            pos = 0
            eof = False
            while True:
                if not eof and len(buf) - pos < MAX_RECORD_BYTES:
                    chunk = fh.read(self.chunk_size)
                    if chunk:
                        del buf[:pos]
                        pos = 0
                        buf += chunk
                        continue
                    eof = True
                if pos >= len(buf):
                    break
                start = pos + STAMP_BYTES
                length = packet_length(buf, start)
                msg = None
                if length is not None and length > 0 and start + length <= len(buf):
                    packet = bytearray(buf[start : start + length])
                    try:
                        msg = decoder.decode(packet)
                    except decode_errors:
                        msg = None
                    if msg is not None and msg.get_type().startswith("UNKNOWN_"):
                        if in_bad:
                            msg = None  # no CRC check possible: do not resync on it
                        else:
                            _fill_unknown_header(dialect, msg, packet)
                            self.unknown += 1
                            if not self.include_unknown:
                                pos = start + length
                                continue
                if msg is None:
                    if not in_bad:
                        self.bad_chunks += 1
                        in_bad = True
                    self.bad_bytes += 1
                    pos += 1
                    continue
                in_bad = False
                (timestamp_us,) = STAMP.unpack_from(buf, pos)
                pos = start + length
                msg._timestamp = timestamp_us * 1e-6
                if not msg.get_type().startswith("UNKNOWN_"):
                    self.messages += 1
                yield TlogRecord(timestamp_us, msg)


def _fill_unknown_header(dialect, msg, packet: bytearray) -> None:
    """Give a MAVLink_unknown the real header so get_srcSystem() etc. work."""
    if packet[0] == MAGIC_V1:
        msgid, incompat, compat, seq, sysid, compid = packet[5], 0, 0, packet[2], packet[3], packet[4]
    else:
        msgid = packet[7] | (packet[8] << 8) | (packet[9] << 16)
        incompat, compat, seq, sysid, compid = packet[2], packet[3], packet[4], packet[5], packet[6]
    msg._header = dialect.MAVLink_header(msgid, incompat, compat, packet[1], seq, sysid, compid)


def iter_tlog(path: PathLike) -> Iterator[TlogRecord]:
    """Shortcut for ``iter(TlogReader(path))``: every decodable record in order."""
    return iter(TlogReader(path))
