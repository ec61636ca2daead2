"""record: connect as a GCS and write everything received (and sent) to a tlog.

Like MAVProxy: records carry wall-clock timestamps, a GCS HEARTBEAT goes out once
per wall second, and every vehicle that appears is asked for all its streams with
REQUEST_DATA_STREAM (MAV_DATA_STREAM_ALL). The file is flushed at least once per
wall second, so a killed recorder loses at most the last second. With a signing key
every frame sent is signed (always MAVLink 2 then) and only frames signed with the key
are recorded; the others count as bad data.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from gcs_tools.tlog import MAGIC_V1, PathLike, TlogWriter, is_vehicle_heartbeat

DEFAULT_RECORD_URL = "udpin:0.0.0.0:14550"
DEFAULT_STREAM_RATE_HZ = 4
HEARTBEAT_PERIOD_S = 1.0
FLUSH_PERIOD_S = 1.0
# A vehicle silent this long is asked for its streams again when it comes back.
VEHICLE_RETURN_S = 5.0

Output = Callable[[str], None]


@dataclass
class RecordResult:
    """What a recording captured."""

    path: str
    received: int = 0
    sent: int = 0
    bad_data: int = 0
    wall_s: float = 0.0
    vehicles: list[int] = field(default_factory=list)  # sysids in order of appearance
    stopped_by: str = "duration"  # or "stop" (the stop event, e.g. SIGINT/SIGTERM)


@contextmanager
def stop_on_signals(stop: threading.Event, signals=(signal.SIGINT, signal.SIGTERM)) -> Iterator[None]:
    """Set ``stop`` on SIGINT/SIGTERM while the block runs (main thread only; a
    no-op elsewhere), then restore the previous handlers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}

    def handler(_signum, _frame):
        stop.set()

    for sig in signals:
        previous[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def record(
    url: str,
    path: PathLike,
    *,
    duration: float | None = None,
    source_system: int = 255,
    source_component: int = 190,
    stream_rate_hz: int = DEFAULT_STREAM_RATE_HZ,
    stop: threading.Event | None = None,
    out: Output | None = None,
    signing_key: bytes | None = None,
) -> RecordResult:
    """Record from ``url`` into the tlog ``path`` until ``duration`` wall seconds
    pass (forever if None) or ``stop`` is set."""
    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    from gcs_tools.connect import open_connection
    from gcs_tools.signing import use_key

    if duration is not None and duration <= 0:
        raise ValueError(f"duration must be positive, got {duration}")
    if not 1 <= stream_rate_hz <= 65535:
        raise ValueError(f"stream rate must be 1..65535 Hz, got {stream_rate_hz}")
    stop = stop if stop is not None else threading.Event()
    say = out or (lambda _text: None)
    conn = open_connection(url, source_system, source_component)
    use_key(conn, signing_key)
    result = RecordResult(path=str(path))
    writer = TlogWriter(path, flush_every_s=FLUSH_PERIOD_S)
    last_seen: dict[tuple[int, int], float] = {}
    speaks_v1: dict[int, bool] = {}  # vehicle sysid -> its HEARTBEATs are MAVLink 1

    def send(msg, force_v1: bool = False) -> None:
        # a MAVLink 1 frame cannot carry a signature: with a key everything goes as MAVLink 2
        conn.mav.send(msg, force_mavlink1=force_v1 and signing_key is None)
        writer.write(int(time.time() * 1e6), msg.get_msgbuf())
        result.sent += 1

    def heartbeat() -> None:
        send(
            mavlink.MAVLink_heartbeat_message(
                mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE, 3
            ),
            force_v1=bool(speaks_v1) and all(speaks_v1.values()),
        )

    def request_streams(sysid: int, compid: int, v1: bool) -> None:
        send(
            mavlink.MAVLink_request_data_stream_message(sysid, compid, mavlink.MAV_DATA_STREAM_ALL, stream_rate_hz, 1),
            force_v1=v1,
        )

    start = time.monotonic()
    next_heartbeat = start
    next_flush = start + FLUSH_PERIOD_S
    say(f"recording {url} to {result.path}" + (f" for {duration:g} s" if duration else ""))
    try:
        while True:
            now = time.monotonic()
            if stop.is_set():
                result.stopped_by = "stop"
                break
            if duration is not None and now - start >= duration:
                result.stopped_by = "duration"
                break
            if now >= next_heartbeat:
                heartbeat()
                next_heartbeat = max(next_heartbeat + HEARTBEAT_PERIOD_S, now)
            if now >= next_flush:
                writer.flush()
                next_flush = now + FLUSH_PERIOD_S
            msg = conn.recv_msg()
            if msg is None:
                wait = min(next_heartbeat, next_flush) - time.monotonic()
                if duration is not None:
                    wait = min(wait, start + duration - time.monotonic())
                conn.select(max(0.0, min(wait, 0.1)))
                continue
            if msg.get_type() == "BAD_DATA":
                result.bad_data += 1
                continue
            raw = msg.get_msgbuf()
            writer.write(int(time.time() * 1e6), raw)
            result.received += 1
            if is_vehicle_heartbeat(msg):
                key = (msg.get_srcSystem(), msg.get_srcComponent())
                seen = last_seen.get(key)
                last_seen[key] = now
                speaks_v1[key[0]] = raw[0] == MAGIC_V1
                if seen is None or now - seen > VEHICLE_RETURN_S:
                    if key[0] not in result.vehicles:
                        result.vehicles.append(key[0])
                    request_streams(key[0], key[1], raw[0] == MAGIC_V1)
                    say(
                        f"vehicle sysid {key[0]} compid {key[1]} (type {msg.type}, autopilot "
                        f"{msg.autopilot}): requested all streams at {stream_rate_hz} Hz"
                    )
    finally:
        result.wall_s = time.monotonic() - start
        try:
            writer.close()
        finally:
            conn.close()
    return result
