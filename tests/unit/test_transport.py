"""parse_endpoint, UdpIn peer learning over real loopback sockets, MemoryTransport."""

from __future__ import annotations

import select
import socket

import pytest

from autopilot.mavlink.transport import (
    PEER_TIMEOUT_S,
    Endpoint,
    MemoryTransport,
    TransportError,
    UdpIn,
    UdpOut,
    parse_endpoint,
)

WAIT_S = 2.0  # upper bound for loopback delivery; normally microseconds


@pytest.mark.parametrize(
    "url, instance, expected",
    [
        ("udpout:127.0.0.1:14550", 0, Endpoint("udpout", "127.0.0.1", 14550)),
        ("udpout:10.0.0.5", 0, Endpoint("udpout", "10.0.0.5", 14550)),
        ("udpin:0.0.0.0:14551", 0, Endpoint("udpin", "0.0.0.0", 14551)),
        ("udpin::14560", 0, Endpoint("udpin", "127.0.0.1", 14560)),
        ("tcpin:0.0.0.0", 0, Endpoint("tcpin", "0.0.0.0", 5760)),
        ("tcp:localhost:5762", 0, Endpoint("tcp", "localhost", 5762)),
        ("udpout:127.0.0.1:14550", 2, Endpoint("udpout", "127.0.0.1", 14570)),
        ("tcpin:0.0.0.0", 3, Endpoint("tcpin", "0.0.0.0", 5790)),
        ("udpin:127.0.0.1", 1, Endpoint("udpin", "127.0.0.1", 14560)),
    ],
)
def test_parse_endpoint_defaults_and_instance_offset(url, instance, expected):
    assert parse_endpoint(url, instance) == expected


def test_endpoint_prints_back_in_connection_string_form():
    assert str(parse_endpoint("udpin:0.0.0.0:14551", 1)) == "udpin:0.0.0.0:14561"


@pytest.mark.parametrize(
    "url",
    [
        "serial:/dev/ttyUSB0:57600",
        "udpout",
        "udpout:1.2.3.4:5:6",
        "udpout:1.2.3.4:port",
        "udpin:0.0.0.0:70000",
        "udpin:0.0.0.0:0",
        "udpout:1.2.3.4:-1",
        "",
        "UDPOUT:1.2.3.4:14550",
    ],
)
def test_bad_endpoint_raises_transport_error_naming_the_url(url):
    with pytest.raises(TransportError) as ei:
        parse_endpoint(url)
    assert repr(url) in str(ei.value)


def test_instance_offset_beyond_65535_is_refused():
    with pytest.raises(TransportError, match="65540"):
        parse_endpoint("udpin:0.0.0.0:65530", instance=1)


def _wait_readable(sock: socket.socket) -> None:
    r, _, _ = select.select([sock], [], [], WAIT_S)
    assert r, "loopback datagram did not arrive"


@pytest.fixture
def udpin():
    t = UdpIn(Endpoint("udpin", "127.0.0.1", 0))  # ephemeral port
    yield t
    t.close()


@pytest.fixture
def client():
    c = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    c.bind(("127.0.0.1", 0))
    c.settimeout(WAIT_S)
    yield c
    c.close()


def test_udpin_learns_its_peer_from_a_datagram_and_replies_to_it(udpin, client):
    port = udpin.sock.getsockname()[1]
    assert not udpin.has_peer()
    udpin.send(b"nobody")  # no peer yet: nothing sent, no error
    assert udpin.send_errors == 0
    client.sendto(b"\xfd hello world", ("127.0.0.1", port))
    _wait_readable(udpin.sock)
    got = udpin.recv(now_s=1.0)
    assert [d.data for d in got] == [b"\xfd hello world"]
    assert got[0].peer == client.getsockname()
    assert udpin.has_peer()
    udpin.send(b"reply")
    data, addr = client.recvfrom(100)
    assert data == b"reply" and addr == ("127.0.0.1", port)


def test_udpin_forgets_a_silent_peer_after_the_timeout(udpin, client):
    port = udpin.sock.getsockname()[1]
    client.sendto(b"\xfd hello world", ("127.0.0.1", port))
    _wait_readable(udpin.sock)
    udpin.recv(now_s=100.0)
    udpin.recv(now_s=100.0 + PEER_TIMEOUT_S)  # exactly the timeout: kept
    assert udpin.has_peer()
    udpin.recv(now_s=100.0 + PEER_TIMEOUT_S + 0.5)
    assert not udpin.has_peer()


def test_a_quiet_socket_reads_nothing_and_the_next_datagram_is_not_missed(udpin, client):
    port = udpin.sock.getsockname()[1]
    for k in range(3):  # the readiness check says "nothing" without consuming anything
        assert udpin.recv(now_s=1.0 + k) == []
    client.sendto(b"\xfd frame one", ("127.0.0.1", port))
    client.sendto(b"\xfd frame two", ("127.0.0.1", port))
    _wait_readable(udpin.sock)
    assert [d.data for d in udpin.recv(now_s=2.0)] == [b"\xfd frame one", b"\xfd frame two"]
    assert udpin.recv(now_s=2.1) == [] and udpin.dropped == 0


def test_udpout_to_a_closed_port_clears_the_icmp_error_and_keeps_reading(client):
    port = client.getsockname()[1]
    client.close()  # nobody listens there any more: each send comes back as ICMP refused
    t = UdpOut(Endpoint("udpout", "127.0.0.1", port))
    try:
        for k in range(5):
            t.send(b"\xfd frame")
            select.select([t.sock], [], [], WAIT_S)  # the ICMP error makes the socket ready
            assert t.recv(now_s=float(k)) == []  # the error is read off, not raised
        assert t.dropped == 0
        assert t.send_errors <= 5
    finally:
        t.close()


def test_the_kernels_drop_count_is_read_when_asked_and_kept_after_close(udpin, client):
    if not udpin.guard.active:
        pytest.skip("no kernel socket filter on this platform")
    port = udpin.sock.getsockname()[1]
    for _ in range(10):
        client.sendto(b"junk that is not MAVLink", ("127.0.0.1", port))
    client.sendto(b"\xfd the last frame", ("127.0.0.1", port))
    _wait_readable(udpin.sock)  # FIFO: the junk before it has been filtered by now
    assert udpin.dropped == 10 and udpin.guard.kernel_dropped == 10  # no recv() was needed
    assert [d.data for d in udpin.recv(now_s=1.0)] == [b"\xfd the last frame"]
    udpin.close()
    assert udpin.dropped == 10


def test_udpin_bind_failure_is_a_transport_error_naming_the_endpoint():
    with pytest.raises(TransportError, match="udpin:203.0.113.1:14550: cannot bind"):
        UdpIn(Endpoint("udpin", "203.0.113.1", 14550))  # TEST-NET-3: not a local address


def test_memory_transport_inject_recv_and_sent():
    t = MemoryTransport()
    assert t.has_peer()
    t.inject(b"a")
    t.inject(b"b", peer="other")
    got = t.recv(0.0)
    assert [(d.data, d.peer) for d in got] == [(b"a", "gcs"), (b"b", "other")]
    assert t.recv(0.0) == []  # drained
    t.send(b"x")
    t.send(b"y")
    assert t.sent == [b"x", b"y"]
