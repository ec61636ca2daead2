"""CanMirror on python-can virtual buses (loopback only, one channel name per test)."""

from __future__ import annotations

import os
import uuid

import can
import dronecan
import pytest

from autopilot.can_mirror import CanMirror, open_bus
from autopilot.can_mirror import encoding as enc

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def channel(request):
    """A virtual channel name no other test uses (python-can's channels are process-global)."""
    return f"{request.node.name}-{uuid.uuid4().hex[:8]}"


@pytest.fixture
def buses(channel):
    opened = []

    def make():
        bus = open_bus(f"virtual:{channel}")
        opened.append(bus)
        return bus

    yield make
    for b in opened:
        b.shutdown()


def drain(bus):
    """Decode every transfer waiting on ``bus``."""
    d = enc.TransferDecoder()
    out = []
    while (msg := bus.recv(timeout=0)) is not None:
        t = d.feed(msg.arbitration_id, bytes(msg.data), extended=msg.is_extended_id, timestamp=msg.timestamp)
        if t is not None:
            out.append(t)
    assert d.malformed == d.orphans == d.unknown_type == 0, d.last_problem
    return out


def test_sixty_simulated_seconds_at_400_hz_arrive_complete_and_in_order(buses):
    mirror_bus, receiver = buses(), buses()
    m = CanMirror(mirror_bus)
    for k in range(24_000):
        now_us = k * 2500
        assert m.publish(now_us, [0.5, 0.55, 0.6, 0.65 + k * 1e-6])
    frames = []
    while (msg := receiver.recv(timeout=0)) is not None:
        frames.append(msg)
    assert len(frames) == 24_000  # one frame per 4-ESC RawCommand
    assert all(f.arbitration_id == (7 << 24) | (1030 << 8) | 10 for f in frames)
    tails = [enc.tail_byte(f.data) for f in frames]
    assert all(t.start_of_transfer and t.end_of_transfer and not t.toggle for t in tails)
    assert [t.transfer_id for t in tails] == [k % 32 for k in range(24_000)]  # no loss, no reordering
    assert [f.timestamp for f in frames[:3]] == [0.0, 0.0025, 0.005]  # simulated time, preserved
    assert frames[-1].timestamp == pytest.approx(59.9975)
    (last,) = enc.decode_frames([enc.Frame(frames[-1].arbitration_id, bytes(frames[-1].data))])
    assert last.esc_raw == tuple(enc.esc_raw_from_thrust(x) for x in (0.5, 0.55, 0.6, 0.65 + 23_999e-6))
    assert m.errors == 0 and m.transfers_sent == {"uavcan.equipment.esc.RawCommand": 24_000}


def test_esc_rate_100_hz_decimates_a_400_hz_mixer(buses):
    mirror_bus, receiver = buses(), buses()
    m = CanMirror(mirror_bus, esc_rate_hz=100)
    sent = [m.publish(k * 2500, [0.3] * 4, [0.1, -0.1]) for k in range(400 * 3)]
    assert sum(sent) == 300
    got = drain(receiver)
    per_second = [sum(1 for t in got if t.short_type == "RawCommand" and s <= t.timestamp < s + 1) for s in range(3)]
    assert per_second == [100, 100, 100]
    arrays = [t for t in got if t.short_type == "ArrayCommand"]
    assert len(arrays) == 300 and arrays[0].actuators[1] == (2, 0, pytest.approx(-0.1, abs=1e-3))


def test_decimation_tolerates_jittered_call_times(buses):
    m = CanMirror(buses(), esc_rate_hz=400)
    times = [k * 2500 + (1 if k % 3 == 1 else -1 if k % 3 == 2 else 0) for k in range(400)]
    assert sum(m.publish(t, [0.2] * 4) for t in times) == 400


def test_bus_load_of_400_hz_esc_and_1_hz_status(buses):
    m = CanMirror(buses())
    # one 8-byte frame (160 worst-case bits) per RawCommand and per NodeStatus:
    # (400 + 1) x 160 bit/s at 1 Mbit/s
    assert m.bus_load() == pytest.approx(0.06416)
    assert m.esc_rate_hz == 400 and not m.rate_capped
    assert m.max_esc_rate_hz == 3123  # 3124 x 160 + 160 = 500 000: not under 50 %


def test_esc_rate_is_capped_under_half_the_bus(buses):
    m = CanMirror(buses(), esc_rate_hz=5000, motors=8, servos=15)
    assert m.rate_capped and m.bus_load() < 0.5
    assert m.bus_load(m.esc_rate_hz + 1) >= 0.5
    # the layout follows publish(): fewer channels, higher cap
    capped = m.esc_rate_hz
    m.publish(0, [0.1] * 4, None)
    assert m.layout == (4, 0) and m.esc_rate_hz > capped


@pytest.mark.filterwarnings("ignore:The 'bustype' argument:DeprecationWarning")  # inside dronecan's driver
def test_node_status_reaches_a_dronecan_node_with_node_id_and_uptime(channel, buses):
    # a passive dronecan node on its python-can driver (virtual interface)
    node = dronecan.make_node(channel, bustype="virtual", bitrate=1_000_000)
    try:
        seen = []
        node.add_handler(
            dronecan.uavcan.protocol.NodeStatus,
            lambda e: seen.append((e.transfer.source_node_id, e.message.uptime_sec, e.message.health, e.message.mode)),
        )
        escs = []
        node.add_handler(dronecan.uavcan.equipment.esc.RawCommand, lambda e: escs.append(list(e.message.cmd)))
        m = CanMirror(buses(), node_id=42)
        for k in range(400 * 3 + 1):  # 3 simulated seconds of 400 Hz loop
            now = k * 2500
            m.publish(now, [0.25, 0.25, 0.5, 0.5])
            m.tick(now)
        for _ in range(50):
            node.spin(0)  # non-blocking: dronecan's python-can driver scales timeouts by 1000
            if len(seen) >= 4 and len(escs) >= 1201:
                break
        assert seen == [(42, 0, 0, 0), (42, 1, 0, 0), (42, 2, 0, 0), (42, 3, 0, 0)]
        assert len(escs) == 1201 and escs[0] == [2047, 2047, 4095, 4095]
    finally:
        node.close()


def test_node_status_reports_warning_and_vendor_code(buses):
    mirror_bus, receiver = buses(), buses()
    m = CanMirror(mirror_bus, node_id=11)
    m.vendor_status_code = 7
    m.tick(0)
    m.health_warning = True
    m.tick(1_000_000)
    m.tick(1_500_000)  # not due: 1 Hz
    status = [t.values for t in drain(receiver)]
    assert [(s["uptime_sec"], s["health"], s["vendor_specific_status_code"]) for s in status] == [
        (0, enc.HEALTH_OK, 7),
        (1, enc.HEALTH_WARNING, 7),
    ]


def test_foreign_and_malformed_frames_are_counted_by_poll_and_ignored(buses):
    mirror_bus, other = buses(), buses()
    m = CanMirror(mirror_bus)
    foreign = enc.TransferEncoder(node_id=77).encode(enc.node_status(5), enc.PRIORITY_NODE_STATUS)[0]
    other.send(can.Message(arbitration_id=foreign.can_id, data=foreign.data, is_extended_id=True))
    other.send(can.Message(arbitration_id=0x123, data=b"\x01\x02", is_extended_id=False))  # 11-bit
    other.send(can.Message(arbitration_id=0x1000, data=b"", is_extended_id=True))  # no tail byte
    same_id = enc.TransferEncoder(node_id=10).encode(enc.raw_command([1.0]), 7)[0]
    other.send(can.Message(arbitration_id=same_id.can_id, data=same_id.data, is_extended_id=True))
    assert m.poll() == 4
    assert (m.foreign_frames, m.malformed_frames, m.node_id_conflicts) == (2, 2, 1)
    assert m.foreign_nodes == {77} and m.errors == 0
    # and the mirror still publishes as before
    assert m.publish(0, [0.5] * 4) and m.transfers_sent["uavcan.equipment.esc.RawCommand"] == 1


class FailingBus(can.BusABC):
    """A bus whose every send fails the way real ones do."""

    def __init__(self, exc):
        self.exc = exc
        self.channel_info = "failing"
        super().__init__(channel="failing")

    def send(self, msg, timeout=None):
        raise self.exc

    def _recv_internal(self, timeout):
        raise can.CanOperationError("receive broke too")


@pytest.mark.parametrize(
    "exc", [can.CanOperationError("Transmit buffer full"), OSError(105, "No buffer space available")]
)
def test_send_failures_are_counted_not_raised(exc):
    bus = FailingBus(exc)
    m = CanMirror(bus)
    for k in range(10):
        assert m.publish(k * 2500, [0.5] * 4, [0.0, 0.1]) is False
    assert m.tick(0) is False
    assert m.errors == 10 * 2 + 1 + 1  # RawCommand + ArrayCommand per cycle, status, receive
    assert "frame 1/" in m.last_error or "receive" in m.last_error
    m.close()


def test_bad_outputs_are_counted_not_raised(buses):
    m = CanMirror(buses())
    assert m.publish(0, [0.5, float("nan"), 0.5, 0.5]) is False
    assert m.errors == 1 and "motor 2 thrust is nan, not finite" in m.last_error


def test_constructor_needs_no_network_and_validates():
    m = CanMirror(FailingBus(OSError("unused")), node_id=99, esc_rate_hz=50)
    assert m.node_id == 99 and m.esc_rate_hz == 50
    with pytest.raises(ValueError, match="esc_rate_hz"):
        CanMirror(FailingBus(OSError()), esc_rate_hz=0)
    with pytest.raises(enc.EncodingError, match="1..127"):
        CanMirror(FailingBus(OSError()), node_id=200)
