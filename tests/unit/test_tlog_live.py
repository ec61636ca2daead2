"""record and replay over loopback UDP (127.0.0.1, ephemeral ports, bounded waits)."""

from __future__ import annotations

import os
import select
import signal
import sys
import threading
import time

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402
from support import LoopbackUdpThread  # noqa: E402

from autopilot.sitl.processes import module_argv, spawn
from gcs_tools import cli  # noqa: E402
from gcs_tools.record import record, stop_on_signals  # noqa: E402
from gcs_tools.replay import replay  # noqa: E402
from gcs_tools.tlog import TlogWriter, load_tlog  # noqa: E402

M = mavlink2
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
T0 = 1_700_000_000_000_000


def small_flight(path, seconds=6.0, rate_hz=30):
    """Vehicle (sysid 1) ATTITUDE at ``rate_hz`` plus HEARTBEATs, and GCS (255) HEARTBEATs."""
    vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
    gcs = M.MAVLink(None, srcSystem=255, srcComponent=190)
    vehicle_packets = []
    with TlogWriter(path) as w:
        for i in range(int(seconds * rate_hz) + 1):
            ts = T0 + int(i * 1e6 / rate_hz)
            if i % rate_hz == 0:
                raw = bytes(M.MAVLink_heartbeat_message(2, 3, 0x51, 0, 3, 3).pack(vehicle))
                w.write(ts, raw)
                vehicle_packets.append(raw)
                w.write(ts, M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(gcs))
            raw = bytes(M.MAVLink_attitude_message(i, 0.01 * i, 0, 0, 0, 0, 0).pack(vehicle))
            w.write(ts, raw)
            vehicle_packets.append(raw)
    return str(path), vehicle_packets


class UdpSink(LoopbackUdpThread):
    """A loopback UDP socket collecting datagrams in a thread."""

    def __init__(self):
        super().__init__(rcvbuf=4 << 20)
        self.datagrams: list[bytes] = []
        self.times: list[float] = []

    def _run(self):
        while not self._stop.is_set():
            ready, _, _ = select.select([self.sock], [], [], 0.02)
            if ready:
                data = self.sock.recv(65535)
                self.datagrams.append(data)
                self.times.append(time.monotonic())

    def wait_for(self, count, timeout=5.0):
        end = time.monotonic() + timeout
        while len(self.datagrams) < count and time.monotonic() < end:
            time.sleep(0.01)
        time.sleep(0.1)  # anything extra would show up now


def test_replay_sends_only_the_vehicle_packets_as_recorded(tmp_path, capsys):
    path, vehicle_packets = small_flight(tmp_path / "f.tlog")
    with UdpSink() as sink:
        code = cli.main(["replay", path, "--mavlink", f"udpout:127.0.0.1:{sink.port}", "--speed", "0"])
        sink.wait_for(len(vehicle_packets))
    assert code == 0
    assert len(sink.datagrams) == len(vehicle_packets)
    assert sink.datagrams == vehicle_packets  # byte for byte, in order, no GCS packets
    assert f"sent {len(vehicle_packets)} packets of vehicle sysid 1" in capsys.readouterr().out


def test_replay_keeps_the_recorded_pace_scaled_by_speed(tmp_path):
    path, vehicle_packets = small_flight(tmp_path / "f.tlog", seconds=2.0, rate_hz=10)
    with UdpSink() as sink:
        result = replay(path, f"udpout:127.0.0.1:{sink.port}", speed=4.0)
        sink.wait_for(len(vehicle_packets))
    assert result.sent == len(vehicle_packets) == len(sink.datagrams) and result.passes == 1
    assert 0.45 <= result.wall_s < 2.0  # 2 s of log at 4x
    assert sink.times[-1] - sink.times[0] == pytest.approx(0.5, abs=0.2)


def test_replay_loops_until_stopped(tmp_path):
    path, vehicle_packets = small_flight(tmp_path / "f.tlog", seconds=0.5, rate_hz=10)
    stop = threading.Event()
    timer = threading.Timer(0.8, stop.set)
    with UdpSink() as sink:
        timer.start()
        result = replay(path, f"udpout:127.0.0.1:{sink.port}", speed=2.0, loop=True, stop=stop)
        timer.join()
    assert result.stopped and result.passes >= 2
    assert result.sent > 2 * len(vehicle_packets)


class FakeVehicle(LoopbackUdpThread):
    """Answers the first datagram's sender with HEARTBEAT (5 Hz) and ATTITUDE (20 Hz)."""

    def __init__(self):
        super().__init__()
        self.mav = M.MAVLink(self, srcSystem=1, srcComponent=1)
        self.parser = M.MAVLink(None)
        self.peer = None
        self.received = []
        self.sent = 0

    def write(self, buf):
        self.sock.sendto(buf, self.peer)
        self.sent += 1

    def _run(self):
        next_hb = next_att = 0.0
        while not self._stop.is_set():
            ready, _, _ = select.select([self.sock], [], [], 0.01)
            if ready:
                data, self.peer = self.sock.recvfrom(65535)
                self.received.extend(self.parser.parse_buffer(data) or [])
            now = time.monotonic()
            if self.peer is None:
                continue
            if now >= next_hb:
                self.mav.heartbeat_send(
                    M.MAV_TYPE_QUADROTOR,
                    M.MAV_AUTOPILOT_ARDUPILOTMEGA,
                    M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                    5,
                    M.MAV_STATE_STANDBY,
                )
                next_hb = now + 0.2
            if now >= next_att:
                self.mav.attitude_send(int(now * 1000) & 0xFFFFFFFF, 0.1, 0.2, 0.3, 0, 0, 0)
                next_att = now + 0.05


def test_record_captures_a_fake_vehicle(tmp_path, capsys):
    path = str(tmp_path / "rec.tlog")
    before = time.time()
    with FakeVehicle() as fake:
        code = cli.main(["record", path, "--connect", f"udpout:127.0.0.1:{fake.port}", "--duration", "1"])
    after = time.time()
    assert code == 0
    out = capsys.readouterr().out
    assert "vehicles: 1" in out
    log = load_tlog(path)
    assert log.bad_bytes == 0
    vehicle = log.vehicle()
    assert (vehicle.sysid, vehicle.type, vehicle.autopilot) == (1, M.MAV_TYPE_QUADROTOR, 3)
    types = [(r.msg.get_srcSystem(), r.msg.get_type()) for r in log.records]
    assert types.count((1, "ATTITUDE")) >= 5 and (1, "HEARTBEAT") in types
    assert (255, "HEARTBEAT") in types and (255, "REQUEST_DATA_STREAM") in types
    assert all(before - 0.1 <= r.timestamp_us * 1e-6 <= after + 0.1 for r in log.records)  # wall clock
    received = len([r for r in log.records if r.msg.get_srcSystem() == 1])
    assert received <= fake.sent
    requests = [m for m in fake.received if m.get_type() == "REQUEST_DATA_STREAM"]
    assert len(requests) == 1
    req = requests[0]
    assert (req.target_system, req.target_component, req.req_stream_id, req.req_message_rate, req.start_stop) == (
        1,
        1,
        M.MAV_DATA_STREAM_ALL,
        4,
        1,
    )
    beats = [m for m in fake.received if m.get_type() == "HEARTBEAT"]
    assert 1 <= len(beats) <= 3 and beats[0].type == M.MAV_TYPE_GCS
    # pymavlink's own reader agrees
    pm = mavutil.mavlink_connection(path)
    count = 0
    while pm.recv_msg() is not None:
        count += 1
    pm.close()
    assert count == len(log.records)


def test_record_stops_on_the_stop_event_and_keeps_the_file(tmp_path):
    path = str(tmp_path / "stop.tlog")
    stop = threading.Event()
    threading.Timer(0.6, stop.set).start()
    with FakeVehicle() as fake:
        result = record(f"udpout:127.0.0.1:{fake.port}", path, stop=stop)
    assert result.stopped_by == "stop" and 0.5 < result.wall_s < 3
    assert result.received > 0 and len(load_tlog(path).records) == result.received + result.sent


def test_stop_on_signals_turns_sigint_into_the_event():
    stop = threading.Event()
    previous = signal.getsignal(signal.SIGINT)
    with stop_on_signals(stop):
        os.kill(os.getpid(), signal.SIGINT)  # no KeyboardInterrupt: the event is set
        assert stop.wait(2.0)
    assert signal.getsignal(signal.SIGINT) is previous


@pytest.mark.skipif(sys.platform == "win32", reason="SIGTERM semantics")
def test_record_killed_with_sigterm_loses_at_most_the_last_second(tmp_path):
    path = str(tmp_path / "term.tlog")
    with FakeVehicle() as fake:
        proc = spawn(module_argv("gcs_tools", "record", path, "--connect", f"udpout:127.0.0.1:{fake.port}"), cwd=ROOT)
        try:
            end = time.monotonic() + 20
            while time.monotonic() < end and (not os.path.exists(path) or os.path.getsize(path) == 0):
                time.sleep(0.05)
            time.sleep(1.6)
            # Before the signal, the file already holds everything but the last second.
            now = time.time()
            on_disk = load_tlog(path)
            assert now - on_disk.end_us * 1e-6 < 1.5
            proc.send_signal(signal.SIGTERM)
            stdout, stderr = proc.communicate(timeout=15)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
    assert proc.returncode == 0, stderr
    assert "recorded" in stdout
    final = load_tlog(path)
    assert final.bad_bytes == 0
    assert len(final.records) >= len(on_disk.records)
    assert final.duration_s > 1.5
