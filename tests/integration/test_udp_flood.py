"""A UDP flood does not crowd out the GCS (issue 13, point 5), on real sockets on 127.0.0.1 in
simulated time: junk is dropped by the kernel filter before it costs a recv, a sender that
floods valid MAVLink is throttled in the kernel while the GCS keeps every answer, the throttle
lifts when the flood stops, and without the filter the user-space checks still count the junk.
The flood's speed is measured by bench/bench_flood.py, not here."""

from __future__ import annotations

import socket

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink2
from support import FakeClock, m

from autopilot.mavlink import udpguard
from autopilot.mavlink.transport import UDP_RCVBUF_BYTES, Endpoint, UdpIn
from autopilot.sitl.runner import attach_mavlink
from autopilot.sitl.vehicles import vehicle_class


def _vehicle():
    v = vehicle_class("quadcopter")(seed=3)
    udp = UdpIn(Endpoint("udpin", "127.0.0.1", 0))
    server = attach_mavlink(v, [udp], FakeClock(v))
    return v, udp, server, ("127.0.0.1", udp.sock.getsockname()[1])


def _socket() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.setblocking(False)
    return s


def _answers(gcs: socket.socket, parser, status: list) -> set[int]:
    got = set()
    while True:
        try:
            data = gcs.recv(65536)
        except BlockingIOError:
            return got
        for msg in parser.parse_buffer(data) or []:
            if msg.get_type() == "PARAM_VALUE":
                got.add(msg.param_index)
            elif msg.get_type() == "SYS_STATUS":
                status.append(msg)


def _flood_and_ask(v, addr, flooder, payloads, steps: int, per_step: int):
    """Each 20 ms of sim time: `per_step` flood datagrams, and a PARAM_REQUEST_READ (by a new
    index) every 10th step. Returns (indices asked, indices answered, datagrams flooded, the
    SYS_STATUS messages received)."""
    gcs = _socket()
    enc = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    parser = mavlink2.MAVLink(None)
    asked, answered, sent, status = [], set(), 0, []
    for step in range(steps):
        for i in range(per_step):
            flooder.sendto(payloads[i % len(payloads)], addr)
            sent += 1
        if step % 10 == 0:
            asked.append(len(asked))
            gcs.sendto(m.MAVLink_param_request_read_message(1, 1, b"", asked[-1]).pack(enc), addr)
        v.run_for(0.02)
        answered |= _answers(gcs, parser, status)
    v.run_for(0.1)
    answered |= _answers(gcs, parser, status)
    gcs.close()
    return asked, answered, sent, status


def _drain(s: socket.socket) -> int:
    """Datagrams waiting on `s`, read and counted."""
    n = 0
    while True:
        try:
            s.recv(65536)
        except BlockingIOError:
            return n
        n += 1


@pytest.fixture
def linux_filter():
    s = _socket()
    ok = udpguard.attach(s)
    s.close()
    if not ok:
        pytest.skip("no kernel socket filter on this platform")


def test_junk_is_dropped_in_the_kernel_and_counted_while_every_request_is_answered(linux_filter):
    v, udp, server, addr = _vehicle()
    assert udp.guard.active
    flooder = _socket()
    junk = [b"\x55" * 60, b"\x00", b"", b"\xfd\x01\x02", b"\xfe" * 7, b"GET / HTTP/1.0\r\n\r\n"]
    asked, answered, sent, status = _flood_and_ask(v, addr, flooder, junk, steps=150, per_step=200)
    assert set(asked) <= answered and len(asked) == 15
    assert udp.guard.kernel_dropped == sent == 30_000  # every junk datagram, and nothing else
    assert udp.dropped == sent  # none reached user space, all counted
    assert len(status) >= 2 and all(s.drop_rate_comm > 9000 for s in status[1:])  # > 90 % lost
    assert status[-1].errors_comm > 0.9 * sent  # the running count (the last second after it)
    flooder.close()
    udp.close()


def test_a_sender_flooding_valid_mavlink_is_throttled_and_released_when_it_stops(linux_filter):
    v, udp, server, addr = _vehicle()
    flooder = _socket()
    enc = mavlink2.MAVLink(None, srcSystem=200, srcComponent=1)
    beats = [m.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(enc)]
    asked, answered, sent, status = _flood_and_ask(v, addr, flooder, beats, steps=150, per_step=200)  # 10 000/s
    me = ("127.0.0.1", flooder.getsockname()[1])
    assert set(asked) <= answered
    assert udp.guard.throttled == {me} and udp.guard.throttles == 1  # the flooder only, not the GCS
    assert udp.guard.kernel_dropped > 0.9 * sent  # in the kernel, before any recv
    with open("/proc/sys/net/core/rmem_max") as fh:  # room for a flood's onset (transport.py)
        room = min(2 * UDP_RCVBUF_BYTES, 2 * int(fh.read()))
    assert udp.sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF) == room
    assert udp.dropped >= udp.guard.kernel_dropped
    assert me not in udp._peers and len(udp._peers) == 1  # the GCS's slot only: no telemetry to a flooder
    _drain(flooder)
    v.run_for(2.5)  # the flood has stopped: two rate windows later the sender is free again
    assert udp.guard.throttled == set()
    assert _drain(flooder) == 0  # 2.5 s of HEARTBEATs went out, none to it
    got_before = server.links[0].stats.received
    for _ in range(5):
        flooder.sendto(beats[0], addr)
    v.run_for(0.1)
    assert server.links[0].stats.received - got_before == 5  # all through again
    v.run_for(1.0)
    assert me in udp._peers and _drain(flooder) > 0  # a peer again, sent the telemetry
    flooder.close()
    udp.close()


def test_without_the_kernel_filter_junk_is_dropped_and_counted_in_user_space(monkeypatch):
    monkeypatch.setattr(udpguard, "attach", lambda sock, throttled=(): False)
    v, udp, server, addr = _vehicle()
    assert not udp.guard.active
    flooder = _socket()
    asked, answered, sent, status = _flood_and_ask(v, addr, flooder, [b"\x55" * 60], steps=50, per_step=50)
    assert set(asked) <= answered
    assert udp.guard.kernel_dropped == 0 and udp.dropped == sent  # each one read and counted
    flooder.close()
    udp.close()
