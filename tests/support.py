"""Test helpers: an in-process vehicle with its MAVLink server on a MemoryTransport, and a
tiny GCS that speaks to it with pymavlink's generated codec (no sockets, sim time only); and
LoopbackUdpThread, the base of the unit tests' fake UDP peers."""

from __future__ import annotations

import os
import socket
import threading

os.environ.setdefault("MAVLINK20", "1")

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.transport import MemoryTransport
from autopilot.sitl.pacer import SimClock
from autopilot.sitl.runner import attach_mavlink
from autopilot.sitl.vehicles import vehicle_class
from autopilot.vehicles.copter import modes as md

m = mavlink2


class _Sink:
    def __init__(self) -> None:
        self.data: list[bytes] = []

    def write(self, b: bytes) -> None:
        self.data.append(bytes(b))


FakeClock = SimClock  # the sim clock as the server's wall clock (deterministic timeouts)


class _Received(list):
    """The messages received, in order, and the same messages by type (`by_type`), so that a
    test polling `of_type` every tick costs the messages of that type, not all of them."""

    def __init__(self) -> None:
        super().__init__()
        self.by_type: dict[str, list] = {}

    def append(self, msg) -> None:
        super().append(msg)
        self.by_type.setdefault(msg.get_type(), []).append(msg)

    def extend(self, msgs) -> None:
        for msg in msgs:
            self.append(msg)

    def clear(self) -> None:
        super().clear()
        self.by_type.clear()


class MemoryGcs:
    """Sends with `send(msg)`, collects everything the vehicle sent in `received`."""

    def __init__(self, transport: MemoryTransport, sysid: int = 255, compid: int = 190) -> None:
        self.t = transport
        self.sink = _Sink()
        self.mav = mavlink2.MAVLink(self.sink, srcSystem=sysid, srcComponent=compid)
        self.parser = mavlink2.MAVLink(None)
        self.parser.robust_parsing = True
        self.received = _Received()
        self._seen = 0

    def send(self, msg) -> None:
        self.mav.send(msg)
        for b in self.sink.data:
            self.t.inject(b)
        self.sink.data.clear()

    def send_raw(self, data: bytes) -> None:
        self.t.inject(data)

    def pump(self) -> list:
        new = self.t.sent[self._seen :]
        self._seen = len(self.t.sent)
        out = []
        for b in new:
            for msg in self.parser.parse_buffer(b) or []:
                if msg.get_type() != "BAD_DATA":
                    out.append(msg)
        self.received.extend(out)
        return out

    def of_type(self, name: str) -> list:
        self.pump()
        return list(self.received.by_type.get(name, ()))

    def clear(self) -> None:
        self.pump()
        self.received.clear()


class Harness:
    """A registered vehicle (default the quadcopter) + MAVLink server on a MemoryTransport +
    MemoryGcs. `c` is the vehicle's flight stack."""

    def __init__(self, seed: int = 1, plant: str = "quadcopter", **kw) -> None:
        self.v = vehicle_class(plant)(seed=seed, **kw)
        self.c = self.v.stack
        self.transport = MemoryTransport()
        self.server = attach_mavlink(self.v, [self.transport], FakeClock(self.v))
        self.gcs = MemoryGcs(self.transport)

    def run(self, seconds: float) -> None:
        self.v.run_for(seconds)
        self.gcs.pump()

    def until(self, cond, timeout_s: float) -> bool:
        ok = self.v.run_until(cond, timeout_s)
        self.gcs.pump()
        return ok

    def command(self, command: int, *params: float, wait_s: float = 0.2):
        """COMMAND_LONG; returns the COMMAND_ACK for it."""
        p = list(params) + [0.0] * (7 - len(params))
        self.gcs.clear()
        self.gcs.send(m.MAVLink_command_long_message(1, 1, command, 0, *p))
        self.run(wait_s)
        acks = [a for a in self.gcs.of_type("COMMAND_ACK") if a.command == command]
        assert acks, f"no COMMAND_ACK for command {command}"
        return acks[-1]

    def send_global_target(
        self,
        lat_deg: float,
        lon_deg: float,
        alt_m: float,
        type_mask: int = 0b110111111000,
        vel_ned=(0, 0, 0),
        time_ms=0,
    ) -> None:
        """SET_POSITION_TARGET_GLOBAL_INT (altitude relative to home) to system 1; by default
        the type mask asks for the position only."""
        lat_e7, lon_e7 = int(lat_deg * 1e7), int(lon_deg * 1e7)
        frame = m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
        msg = m.MAVLink_set_position_target_global_int_message
        self.gcs.send(msg(time_ms, 1, 1, frame, type_mask, lat_e7, lon_e7, alt_m, *vel_ned, 0, 0, 0, 0, 0))

    def statustexts(self) -> list[str]:
        return [s.text for s in self.gcs.of_type("STATUSTEXT")]

    def wait_position(self) -> None:
        assert self.until(lambda: self.c.est.position_ok, 30), "estimator never got a position"

    def wait_home(self) -> Harness:
        """Wait for a position estimate and the home it sets; returns self (for fixtures)."""
        self.wait_position()
        assert self.until(lambda: self.c.home is not None, 10)
        return self

    def takeoff(self, alt: float = 10.0) -> None:
        self.wait_position()
        assert self.c.set_mode(md.GUIDED)[0] == 0
        assert self.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
        assert self.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, alt).result == 0
        assert self.until(lambda: self.c.alt_above_home_m() > alt - 0.3 and self.c.landed_state == 2, 40)


def joined_statustexts(msgs) -> list[str]:
    """STATUSTEXT texts with MAVLink 2 chunks (same non-zero id) joined again."""
    out: list[str] = []
    open_ids: dict[int, int] = {}
    for s in msgs:
        ident = getattr(s, "id", 0)
        if ident and ident in open_ids and getattr(s, "chunk_seq", 0) > 0:
            out[open_ids[ident]] += s.text
        else:
            if ident:
                open_ids[ident] = len(out)
            out.append(s.text)
    return out


def record_scripted_flight(v, path: str, script: dict, script_hz: int, duration_s: float, speedup: float = 0.0) -> None:
    """Fly `v` for duration_s with its tlog recorded to `path`, a MemoryGcs sending
    script[t_us] at simulated time t_us from a scheduler task at script_hz (so every command
    lands on the same tick whatever the speedup)."""
    from autopilot.sitl.pacer import Pacer
    from autopilot.sitl.runner import Runner, RunOptions
    from autopilot.sitl.tlog_recorder import TlogRecorder

    t = MemoryTransport()
    pacer = Pacer(speedup)
    server = attach_mavlink(v, [t], pacer)
    gcs = MemoryGcs(t)

    def gcs_script(now_us: int) -> None:
        msg = script.get(now_us)
        if msg is not None:
            gcs.send(msg)

    v.add_task("script", script_hz, gcs_script)
    rec = TlogRecorder(server, path)
    runner = Runner(v, server, pacer, RunOptions(speedup, duration_s=duration_s))
    runner.closers.append(rec.close)
    runner.run()


class LoopbackUdpThread:
    """A UDP socket on 127.0.0.1 served by `_run` in a thread while the `with` block runs."""

    def __init__(self, rcvbuf: int | None = None):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if rcvbuf is not None:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        self.sock.bind(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        raise NotImplementedError

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=5)
        self.sock.close()


def compiled_kernel_or_skip(module: str):
    """The numba kernel module `module` (plants.common.compiled.kernel), or skip the test where
    numba is missing or MAVSITL_JIT=0."""
    import pytest

    from plants.common import compiled

    pytest.importorskip("numba")
    k = compiled.kernel(module)
    if k is None:
        pytest.skip("MAVSITL_JIT=0")
    return k
