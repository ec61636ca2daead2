"""A TCP client that connects and stalls (never reads), or sends half a packet, or pours bytes
in, does not block the loop or the other clients (real sockets on 127.0.0.1, sim time)."""

from __future__ import annotations

import socket
import time

from pymavlink.dialects.v20 import ardupilotmega as mavlink2
from support import FakeClock, m

from autopilot.mavlink.transport import MAX_TCP_CLIENTS, Endpoint, TcpIn
from autopilot.sitl.runner import attach_mavlink
from autopilot.sitl.vehicles import vehicle_class


def _client(port: int) -> socket.socket:
    c = socket.create_connection(("127.0.0.1", port), timeout=2.0)
    c.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # fills fast when nobody reads
    return c


def _frame(msg) -> bytes:
    enc = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    return msg.pack(enc)


def test_stalled_half_packet_and_flooding_clients_do_not_block_the_others():
    v = vehicle_class("quadcopter")(seed=2)
    tcp = TcpIn(Endpoint("tcpin", "127.0.0.1", 0))
    port = tcp.listener.getsockname()[1]
    server = attach_mavlink(v, [tcp], FakeClock(v))
    stalled = _client(port)  # never reads anything
    half = _client(port)
    req = _frame(m.MAVLink_param_request_read_message(1, 1, b"SYSID_MYGCS", -1))
    half.sendall(req[: len(req) // 2])  # ... and never the rest
    flood = _client(port)
    flood.setblocking(False)
    good = _client(port)
    good.setblocking(False)
    stalled.sendall(_frame(m.MAVLink_request_data_stream_message(1, 1, 0, 50, 1)))  # all streams
    v.run_for(0.1)
    assert len(tcp._peers) == 4
    for c in tcp._peers:  # small buffers: the stall shows soon
        c.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
    wall0 = time.monotonic()
    answers, sent_junk = 0, 0
    parser = mavlink2.MAVLink(None)
    for step in range(300):  # 6 s of sim time
        try:
            sent_junk += flood.send(b"\x55" * 65536)
        except BlockingIOError:
            pass
        if step % 25 == 0:
            good.sendall(req)
        v.run_for(0.02)
        try:
            while True:
                data = good.recv(65536)
                for msg in parser.parse_buffer(data) or []:
                    if msg.get_type() == "PARAM_VALUE" and msg.param_id == "SYSID_MYGCS":
                        answers += 1
        except BlockingIOError:
            pass
    wall = time.monotonic() - wall0
    assert answers >= 11  # 12 asked, at most the last in flight
    assert sent_junk > 1_000_000  # the flood really poured in
    assert server.links[0].stats.bad > 0  # the junk was parsed as junk
    assert wall < 60  # nothing blocked (6 s sim)
    assert tcp.send_errors > 0  # the stalled client's sends were dropped
    half.sendall(req[len(req) // 2 :])  # the rest arrives late: still parsed
    v.run_for(0.1)
    for c in (stalled, half, flood, good):
        c.close()
    tcp.close()


def test_clients_beyond_the_cap_are_refused_not_queued():
    v = vehicle_class("quadcopter")(seed=2)
    tcp = TcpIn(Endpoint("tcpin", "127.0.0.1", 0))
    port = tcp.listener.getsockname()[1]
    attach_mavlink(v, [tcp], FakeClock(v))
    clients = []
    for _ in range(MAX_TCP_CLIENTS + 2):  # accepted as they come (backlog 4)
        clients.append(_client(port))
        v.run_for(0.04)
    assert len(tcp._peers) == MAX_TCP_CLIENTS and tcp.dropped == 2
    for c in clients:
        c.close()
    tcp.close()
