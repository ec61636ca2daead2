"""replay: send a recorded flight's vehicle packets to a GCS at the recorded pace.

Only the vehicle's packets are sent (the system whose HEARTBEAT has autopilot !=
INVALID), byte for byte as recorded, so QGroundControl or MAVProxy show the flight
as if the vehicle were live. Anything the GCS sends back is read and ignored. With a
signing key each packet is packed again and signed as it is sent (gcs_tools.signing
.Resigner), for a GCS that accepts only signed frames; message ids the dialect does not
know cannot be packed again and are left out (counted in ``unsignable``).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from gcs_tools.tlog import PathLike, TlogFormatError, load_tlog

DEFAULT_REPLAY_URL = "udpout:127.0.0.1:14550"

Output = Callable[[str], None]


@dataclass
class ReplayResult:
    """What a replay sent."""

    path: str
    vehicle_sysid: int
    sent: int = 0
    passes: int = 0
    wall_s: float = 0.0
    log_s: float = 0.0  # span of the vehicle's records
    stopped: bool = False
    unsignable: int = 0  # packets left out: unknown message ids cannot be signed


def replay(
    path: PathLike,
    url: str = DEFAULT_REPLAY_URL,
    *,
    speed: float = 1.0,
    loop: bool = False,
    stop: threading.Event | None = None,
    out: Output | None = None,
    signing_key: bytes | None = None,
) -> ReplayResult:
    """Send the vehicle's packets of tlog ``path`` to ``url``.

    ``speed`` scales the recorded pace (2 = twice as fast, 0 = as fast as
    possible). With ``loop`` the log starts over until ``stop`` is set. With
    ``signing_key`` every packet goes out signed with it, and the GCS's replies are
    accepted only when signed with it.
    """
    from pymavlink import mavutil

    from gcs_tools.signing import Resigner, use_key

    if not speed >= 0:
        raise ValueError(f"speed must be >= 0, got {speed}")
    stop = stop if stop is not None else threading.Event()
    say = out or (lambda _text: None)
    tlog = load_tlog(path, include_unknown=True)
    vehicle = tlog.vehicle()
    if vehicle is None:
        raise TlogFormatError(f"{tlog.path}: nothing to replay: no vehicle HEARTBEAT (autopilot other than INVALID)")
    packets = [(ts, msg) for ts, msg in tlog.records if msg.get_srcSystem() == vehicle.sysid]
    result = ReplayResult(path=tlog.path, vehicle_sysid=vehicle.sysid, log_s=(packets[-1][0] - packets[0][0]) * 1e-6)
    try:
        conn = mavutil.mavlink_connection(url, dialect="ardupilotmega", input=False)
    except (OSError, ValueError, ImportError) as exc:
        raise ValueError(f"cannot open connection {url!r}: {exc}") from exc
    use_key(conn, signing_key)
    resign = Resigner(conn).packet if signing_key is not None else None
    say(
        f"replaying {len(packets)} packets of vehicle sysid {vehicle.sysid} "
        f"({result.log_s:.1f} s) to {url} at "
        + ("full speed" if speed == 0 else f"{speed:g}x")
        + (", signed" if resign else "")
    )
    started = time.monotonic()
    try:
        while not stop.is_set():
            pass_start = time.monotonic()
            first_us = packets[0][0]
            for index, (ts, msg) in enumerate(packets):
                if speed > 0:
                    due = pass_start + (ts - first_us) * 1e-6 / speed
                    delay = due - time.monotonic()
                    if delay > 0 and stop.wait(delay):
                        break
                elif stop.is_set():
                    break
                raw = resign(msg) if resign else bytes(msg.get_msgbuf())
                if raw is None:
                    result.unsignable += 1
                    continue
                conn.write(raw)
                result.sent += 1
                if speed > 0 and index % 50 == 0:
                    _drain(conn)
            else:
                result.passes += 1
                if loop:
                    continue
            break
    finally:
        result.stopped = stop.is_set()
        result.wall_s = time.monotonic() - started
        conn.close()
    return result


def _drain(conn) -> None:
    """Read and drop what the GCS sent (a udpin link also learns its peer this way)."""
    for _ in range(100):
        if conn.recv_msg() is None:
            return
