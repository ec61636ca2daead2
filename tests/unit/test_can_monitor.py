"""can-monitor: decoding the mirror on a virtual bus, over CAN-over-MAVLink, and its CLI."""

from __future__ import annotations

import csv
import os
import socket
import threading
import time
import uuid

import can
import pytest

from autopilot.can_mirror import CanMirror, open_bus
from autopilot.can_mirror import encoding as enc
from gcs_tools import cli
from gcs_tools.can_monitor import MAV_CMD_CAN_FORWARD, open_monitor_bus, run_can_monitor
from gcs_tools.errors import EXIT_LINK, EXIT_OK, EXIT_USAGE

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402


@pytest.fixture
def channel(request):
    return f"{request.node.name}-{uuid.uuid4().hex[:8]}"


def fly(mirror, seconds, start_us=0, servos=None):
    """Drive the mirror like a 400 Hz mixer loop over ``seconds`` of simulated time."""
    for k in range(int(seconds * 400)):
        now = start_us + k * 2500
        mirror.publish(now, [0.5, 0.5, 0.6, 0.6], servos)
        mirror.tick(now)


def test_run_can_monitor_prints_decoded_values_and_rates(channel):
    monitor_bus = open_bus(f"virtual:{channel}")
    mirror = CanMirror(open_bus(f"virtual:{channel}"))
    try:
        fly(mirror, 3.5, servos=[0.25, -0.5])
        lines = []
        result = run_can_monitor(monitor_bus, lines.append, count=3)
    finally:
        mirror.close()
        monitor_bus.shutdown()
    assert len(lines) == 3 and result.lines == 3
    assert lines[0].startswith("t 0.000 s")
    assert lines[1].startswith("t 1.000 s")
    line = lines[1]
    assert "RawCommand n10 400/s esc 4095 4095 4914 4914 (0.500 0.500 0.600 0.600)" in line
    assert "ArrayCommand n10 400/s act 1:+0.250 2:-0.500" in line
    assert "NodeStatus n10 1/s up 1s OK OPERATIONAL vendor 0" in line
    assert result.malformed == 0


def test_run_can_monitor_writes_csv_rows(channel, tmp_path):
    monitor_bus = open_bus(f"virtual:{channel}")
    mirror = CanMirror(open_bus(f"virtual:{channel}"), node_id=12)
    path = tmp_path / "can.csv"
    try:
        fly(mirror, 1.2)
        with open(path, "w", newline="") as fh:
            result = run_can_monitor(monitor_bus, lambda _line: None, csv_file=fh, count=1)
    finally:
        mirror.close()
        monitor_bus.shutdown()
    rows = list(csv.DictReader(open(path, newline="")))
    assert result.csv_rows == len(rows) == 400 * 4 + 4  # 400 RawCommands x 4 ESCs + NodeStatus fields
    first = rows[0]
    assert (first["type"], first["node"]) in {("NodeStatus", "12"), ("RawCommand", "12")}
    esc = [r for r in rows if r["type"] == "RawCommand"]
    assert esc[0]["channel"] == "esc1" and esc[0]["raw"] == "4095"
    assert float(esc[0]["value"]) == pytest.approx(0.5, abs=1e-3)
    assert [int(r["transfer_id"]) for r in esc[::4][:40]] == [k % 32 for k in range(40)]
    assert float(esc[-1]["time_s"]) == pytest.approx(0.9975)


def test_monitor_counts_malformed_frames(channel):
    monitor_bus = open_bus(f"virtual:{channel}")
    other = open_bus(f"virtual:{channel}")
    try:
        other.send(can.Message(arbitration_id=0x55, data=b"\x01", is_extended_id=False, timestamp=0.0))
        mirror = CanMirror(other)
        fly(mirror, 1.1)
        lines = []
        result = run_can_monitor(monitor_bus, lines.append, count=1)
    finally:
        other.shutdown()
        monitor_bus.shutdown()
    assert result.malformed == 1 and "1 malformed" in lines[0] and "11-bit" in lines[0]


def _publish_in_background(spec, stop):
    bus = open_bus(spec)
    mirror = CanMirror(bus)
    k = 0
    while not stop.is_set():  # about 20 x faster than real time
        now = k * 2500
        mirror.publish(now, [0.25] * 4)
        mirror.tick(now)
        k += 1
        if k % 20 == 0:
            time.sleep(0.0025)
    mirror.close()


def test_cli_can_monitor_on_a_virtual_bus_with_count(channel, capsys, tmp_path):
    stop = threading.Event()
    publisher = threading.Thread(target=_publish_in_background, args=(f"virtual:{channel}", stop), daemon=True)
    publisher.start()
    try:
        code = cli.main(
            ["can-monitor", "--bus", f"virtual:{channel}", "--count", "2", "--csv", str(tmp_path / "out.csv")]
        )
    finally:
        stop.set()
        publisher.join(timeout=5)
    out = capsys.readouterr().out.splitlines()
    assert code == EXIT_OK
    assert len(out) == 3, out
    assert "RawCommand n10 400/s esc 2047 2047 2047 2047 (0.250 0.250 0.250 0.250)" in out[1]
    assert "NodeStatus n10 1/s" in out[1]
    assert out[2].endswith(f"CSV rows in {tmp_path / 'out.csv'}") and "malformed" in out[2]


def test_cli_can_monitor_bus_errors(capsys):
    assert cli.main(["can-monitor", "--bus", "vcan0", "--count", "1"]) == EXIT_USAGE
    assert "virtual:NAME, slcan:DEVICE, socketcan:IFACE or mavcan:URL" in capsys.readouterr().err
    assert cli.main(["can-monitor", "--bus", "slcan-pty:", "--count", "1"]) == EXIT_USAGE
    assert cli.main(["can-monitor", "--bus", "socketcan:nocan9", "--duration", "1"]) == EXIT_LINK
    assert "no network interface 'nocan9'" in capsys.readouterr().err
    args = cli.parse_args(["can-monitor", "--bus", "mavcan:udpin:127.0.0.1:1"])
    assert (args.count, args.duration, args.timeout, args.mavcan_bus) == (None, None, None, 1)
    assert (args.target_system, args.target_component) == (1, 1)


def _free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class FakeCanForwardingVehicle(threading.Thread):
    """Sysid 1 compid 1 over udpout: HEARTBEATs; after MAV_CMD_CAN_FORWARD, CAN_FRAMEs of a
    RawCommand stream (plus one for another bus and one for another GCS, to be ignored)."""

    def __init__(self, port):
        super().__init__(daemon=True)
        self.conn = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=1, source_component=1, dialect="ardupilotmega"
        )
        self.stop = threading.Event()
        self.requests = []

    def run(self):
        encoder = enc.TransferEncoder(node_id=10)
        asker = None
        last_hb = 0.0
        k = 0
        while not self.stop.is_set():
            now = time.monotonic()
            if now - last_hb > 0.1:
                self.conn.mav.heartbeat_send(2, 3, 0, 0, 0)
                last_hb = now
            m = self.conn.recv_match(type="COMMAND_LONG", blocking=False)
            if m is not None and m.command == MAV_CMD_CAN_FORWARD:
                self.requests.append(
                    (m.get_srcSystem(), m.get_srcComponent(), m.target_system, m.target_component, m.param1)
                )
                asker = (m.get_srcSystem(), m.get_srcComponent(), int(m.param1) - 1)
                self.conn.mav.command_ack_send(MAV_CMD_CAN_FORWARD, 0)
            if asker is not None:
                f = encoder.encode(enc.raw_command([0.1, 0.2, 0.3, 0.4]), enc.PRIORITY_ESC)[0]
                data, can_id = f.data.ljust(8, b"\0"), f.can_id | 1 << 31
                self.conn.mav.can_frame_send(asker[0], asker[1], asker[2], len(f.data), can_id, data)
                if k == 5:  # another bus, another GCS
                    self.conn.mav.can_frame_send(asker[0], asker[1], asker[2] + 1, len(f.data), can_id, data)
                    self.conn.mav.can_frame_send(77, asker[1], asker[2], len(f.data), can_id, data)
                k += 1
            time.sleep(0.005)
        self.conn.close()


def test_mavcan_monitor_requests_forwarding_and_decodes_can_frames():
    port = _free_udp_port()
    vehicle = FakeCanForwardingVehicle(port)
    vehicle.start()
    lines = []
    bus = open_monitor_bus(f"mavcan:udpin:127.0.0.1:{port}", source_system=250, source_component=189)
    try:
        result = run_can_monitor(bus, lines.append, count=1)
    finally:
        bus.shutdown()
        vehicle.stop.set()
        vehicle.join(timeout=5)
    assert bus.ignored == 2 and bus.forward_requests >= 1
    assert vehicle.requests and vehicle.requests[0] == (250, 189, 1, 1, 1.0)
    assert len(lines) == 1
    assert "RawCommand n10" in lines[0] and "esc 819 1638 2457 3276" in lines[0]
    assert result.malformed == 0 and result.transfers >= 50
