"""open_bus specs and the SLCAN pseudo-terminal route across a process boundary."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
import uuid

import can
import pytest

from autopilot.can_mirror import BusUnavailableError, CanBusError, CanMirror, UnknownBusSpecError, open_bus
from autopilot.can_mirror.buses import PtySlcanBus, parse_slcan_frame, slcan_line

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CHILD_TIMEOUT_S = 20.0


@pytest.mark.parametrize("spec", ["", "vcan0", "udp:239.0.0.1", "virtual:", "socketcan:", "slcan:"])
def test_unknown_or_incomplete_specs_name_the_spec_and_the_choices(spec):
    with pytest.raises(UnknownBusSpecError) as info:
        open_bus(spec)
    assert repr(spec) in str(info.value)
    assert isinstance(info.value, CanBusError) and isinstance(info.value, ValueError)
    if ":" not in spec or spec.startswith("udp"):
        assert "virtual:NAME" in str(info.value) and "slcan-pty:" in str(info.value)


def test_missing_socketcan_interface_is_a_clear_error():
    iface = "vcan" + uuid.uuid4().hex[:6]
    with pytest.raises(BusUnavailableError, match=f"no network interface '{iface}'.*ip link add"):
        open_bus(f"socketcan:{iface}")


def test_missing_slcan_device_is_a_clear_error(tmp_path):
    with pytest.raises(BusUnavailableError, match="no device"):
        open_bus(f"slcan:{tmp_path / 'ttyNONE'}")


def test_virtual_bus_preserves_timestamps_and_does_not_echo():
    name = f"buses-{uuid.uuid4().hex}"
    a, b = open_bus(f"virtual:{name}"), open_bus(f"virtual:{name}")
    try:
        a.send(can.Message(arbitration_id=0x10, data=b"\xc0", timestamp=12.5))
        msg = b.recv(timeout=1)
        assert msg is not None and msg.timestamp == 12.5
        assert a.recv(timeout=0) is None
    finally:
        a.shutdown()
        b.shutdown()


def test_slcan_lines_round_trip():
    msg = can.Message(arbitration_id=0x0704060A, is_extended_id=True, data=bytes.fromhex("ff7c000a03ffffc3"))
    line = slcan_line(msg)
    assert line == b"T0704060A8FF7C000A03FFFFC3\r"
    back = parse_slcan_frame(line[:-1].decode())
    assert (back.arbitration_id, back.is_extended_id, bytes(back.data)) == (0x0704060A, True, bytes(msg.data))
    assert slcan_line(can.Message(arbitration_id=0x123, is_extended_id=False, data=b"\x01")) == b"t123101\r"
    with pytest.raises(ValueError):
        parse_slcan_frame("T0704060A8FF")


@pytest.fixture
def pty_bus():
    try:
        bus = open_bus("slcan-pty:")
    except OSError as exc:
        pytest.skip(f"pseudo-terminals are not available here: {exc}")
    yield bus
    bus.shutdown()


def _talk(fd, command: bytes, timeout=2.0) -> bytes:
    os.write(fd, command)
    deadline = time.monotonic() + timeout
    reply = b""
    while not reply.endswith((b"\r", b"\a")) and time.monotonic() < deadline:
        try:
            reply += os.read(fd, 64)
        except BlockingIOError:
            time.sleep(0.01)
    return reply


def test_pty_adapter_answers_commands_and_forwards_frames_only_when_open(pty_bus):
    fd = os.open(pty_bus.device_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        pty_bus.send(can.Message(arbitration_id=0x1000, data=b"\xc0"))  # closed: dropped
        assert pty_bus.dropped_closed == 1
        assert _talk(fd, b"S8\r") == b"\r"
        assert _talk(fd, b"V\r") == b"V1013\r"
        assert _talk(fd, b"O\r") == b"\r"
        pty_bus.send(can.Message(arbitration_id=0x1000, data=b"\xc0"))
        assert _talk(fd, b"") == b"T000010001C0\r"
        # a frame from the client is received by the owner; garbage is NACKed
        assert _talk(fd, b"T000011221C5\r") == b"Z\r"
        msg = pty_bus.recv(timeout=1)
        assert msg is not None and (msg.arbitration_id, bytes(msg.data)) == (0x1122, b"\xc5")
        assert _talk(fd, b"?junk\r") == b"\a"
        assert _talk(fd, b"C\r") == b"\r"
    finally:
        os.close(fd)


def test_a_client_that_stops_reading_costs_errors_not_exceptions(pty_bus):
    fd = os.open(pty_bus.device_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        assert _talk(fd, b"O\r") == b"\r"
        m = CanMirror(pty_bus)
        for k in range(5000):  # about 130 kB of SLCAN text, never read
            m.publish(k * 2500, [0.5] * 4)
        assert m.errors > 0 and "buffer full" in m.last_error
        assert pty_bus.frames_dropped_full == m.errors
    finally:
        os.close(fd)


def test_pty_link_names_the_slave_and_is_removed(tmp_path):
    link = tmp_path / "vehicle-can"
    try:
        bus = PtySlcanBus(link=str(link))
    except OSError as exc:
        pytest.skip(f"pseudo-terminals are not available here: {exc}")
    assert os.readlink(link) == bus.device_path
    bus.shutdown()
    assert not os.path.lexists(link)
    (tmp_path / "file").write_text("x")
    with pytest.raises(CanBusError, match="not a symlink"):
        PtySlcanBus(link=str(tmp_path / "file"))


PYTHON_CAN_READER = """
import sys, can
from autopilot.can_mirror import encoding as enc
bus = can.Bus(interface="slcan", channel=sys.argv[1], bitrate=1000000, sleep_after_open=0)
decoder = enc.TransferDecoder()
try:
    while True:
        msg = bus.recv(timeout=10)
        if msg is None:
            sys.exit("no frame in 10 s")
        t = decoder.feed(msg.arbitration_id, bytes(msg.data), extended=msg.is_extended_id)
        if t is not None and t.short_type == "RawCommand":
            print(t.source_node, t.transfer_id, *t.esc_raw, flush=True)
            break
finally:
    bus.shutdown()
"""

DRONECAN_READER = """
import sys, time, dronecan
node = dronecan.make_node("slcan:" + sys.argv[1], bitrate=1000000)
got = []
node.add_handler(dronecan.uavcan.equipment.esc.RawCommand,
                 lambda e: got.append((e.transfer.source_node_id, list(e.message.cmd))))
deadline = time.monotonic() + 10
while not got and time.monotonic() < deadline:
    node.spin(0.05)
node.close()
if not got:
    sys.exit("no RawCommand in 10 s")
print(got[0][0], *got[0][1], flush=True)
"""


def _serve_until_child_exits(pty_bus, code):
    """Run a reader child on the pty slave while the mirror publishes at ~400 Hz wall."""
    pytest.importorskip("serial", reason="SLCAN clients need pyserial")
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    child = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code), pty_bus.device_path],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=env,
    )
    m = CanMirror(pty_bus, node_id=23)
    deadline = time.monotonic() + CHILD_TIMEOUT_S
    k = 0
    try:
        while child.poll() is None and time.monotonic() < deadline:
            now = k * 2500
            m.publish(now, [0.25, 0.5, 0.75, 1.0])
            m.tick(now)
            k += 1
            time.sleep(0.0025)
    finally:
        if child.poll() is None:
            child.kill()
        out, errout = child.communicate(timeout=10)
    assert child.returncode == 0, f"reader failed ({child.returncode}): {errout[-2000:]}"
    return out.split(), m


def test_slcan_pty_route_to_a_python_can_process(pty_bus):
    words, m = _serve_until_child_exits(pty_bus, PYTHON_CAN_READER)
    assert words[0] == "23" and words[2:] == ["2047", "4095", "6143", "8191"]
    assert m.errors == 0


def test_slcan_pty_route_to_a_dronecan_process(pty_bus):
    words, m = _serve_until_child_exits(pty_bus, DRONECAN_READER)
    assert words == ["23", "2047", "4095", "6143", "8191"]
