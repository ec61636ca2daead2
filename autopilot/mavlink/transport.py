"""Byte transports for MAVLink links, named in pymavlink's connection-string notation:
`udpout:HOST:PORT` (send to a fixed address, hear replies on the same socket),
`udpin:HOST:PORT` (bind, learn peers from what arrives), `tcpin:HOST:PORT` (listen, accept
clients), `tcp:HOST:PORT` (connect out). All are non-blocking and polled by the server.

A flood must not take the loop down: on Linux a socket filter drops in the kernel what cannot
be MAVLink and throttles a sender that floods (udpguard.py); each UDP `recv()` then takes at
most MAX_READS_PER_POLL datagrams off the socket (the kernel drops what its buffer cannot hold
beyond that) and passes on at most MAX_DATAGRAMS_PER_POLL of them, MAX_DATAGRAMS_PER_PEER per
sender, so a flooder uses up its own share and the GCS's requests still get through; TCP reads
at most MAX_BYTES_PER_POLL per client; a UDP socket with nothing waiting costs one poll(2) with
a zero timeout, not a failing recv. `dropped` counts what was lost before parsing: what the
kernel dropped (filtered, throttled, overflowed: SO_MEMINFO, read when `dropped` is), datagrams
that do not start with a MAVLink magic byte and those over the shares. A query string on the
URL (`?loss=0.3&seed=7`) asks for link faults (autopilot/mavlink/linkfault.py);
`endpoints.open_transport` opens either."""

from __future__ import annotations

import errno
import select
import socket
from dataclasses import dataclass, field

from autopilot.mavlink.udpguard import WINDOW_S, KernelGuard


class TransportError(OSError):
    """A link could not be opened; the message names the endpoint and the reason."""


DEFAULT_PORTS = {"udpout": 14550, "udpin": 14550, "tcpin": 5760, "tcp": 5760}
PEER_TIMEOUT_S = 30.0
MAX_DATAGRAMS_PER_POLL = 64  # parsed per endpoint and poll (50 Hz of sim time)
MAX_DATAGRAMS_PER_PEER = 16  # parsed per sender and poll: a flooder cannot crowd out the GCS
MAX_READS_PER_POLL = 1024  # datagrams taken off the socket per poll; the kernel drops the rest
MAX_BYTES_PER_POLL = 65536  # per TCP client and poll
# asked socket buffer: Linux's default (212992 B) holds only ~256 small datagrams, which a flood
# fills between two polls of a loop short of CPU, before the flooder is throttled
UDP_RCVBUF_BYTES = 1 << 20
MAX_UDP_PEERS = 16  # udpin: further senders are not answered until one times out
MAX_TCP_CLIENTS = 8
MAVLINK_MAGIC = (0xFD, 0xFE)  # v2, v1: the first byte of every MAVLink datagram


@dataclass(frozen=True)
class Endpoint:
    kind: str
    host: str
    port: int

    def __str__(self) -> str:
        return f"{self.kind}:{self.host}:{self.port}"


def parse_endpoint(url: str, instance: int = 0) -> Endpoint:
    """Parse `kind:host:port`; `instance` adds 10*N to the port, as ArduPilot SITL's -I."""
    parts = url.split(":")
    if len(parts) not in (2, 3) or parts[0] not in DEFAULT_PORTS:
        raise TransportError(
            f"bad MAVLink endpoint {url!r}: expected one of {', '.join(k + ':HOST:PORT' for k in DEFAULT_PORTS)}"
        )
    kind, host = parts[0], parts[1] or "127.0.0.1"  # no host: loopback only, never the network
    if len(parts) == 2 and parts[1].isdigit():  # `udpin:14551`: a port on loopback
        parts, host = [kind, "127.0.0.1", parts[1]], "127.0.0.1"
    try:
        port = int(parts[2]) if len(parts) == 3 else DEFAULT_PORTS[kind]
    except ValueError:
        raise TransportError(f"bad port in MAVLink endpoint {url!r}") from None
    port += 10 * instance
    if not 0 < port < 65536:
        raise TransportError(f"port {port} out of range in {url!r}")
    return Endpoint(kind, host, port)


@dataclass
class Datagram:
    data: bytes
    peer: object  # opaque id of the sender (address or client socket)


@dataclass
class Transport:
    """Base: `recv()` returns what arrived since the last call, `send()` goes to every peer."""

    endpoint: Endpoint
    send_errors: int = 0
    stream: bool = False
    dropped: int = 0  # datagrams (or TCP chunks) lost before parsing: junk, overflow
    _peers: dict = field(default_factory=dict)

    def recv(self, now_s: float) -> list[Datagram]:
        raise NotImplementedError

    def advance(self, now_us: int) -> None:
        """Simulated time, set by the server before every poll (used by link faults)."""

    def send(self, data: bytes) -> None:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def has_peer(self) -> bool:
        return bool(self._peers)


def _udp_socket() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setblocking(False)
    try:  # the kernel caps it at net.core.rmem_max without an error
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, UDP_RCVBUF_BYTES)
    except OSError:
        pass
    return s


class _UdpReader:
    """Bounded reads with per-sender shares (module docstring), behind the kernel filter of
    udpguard.py; `dropped` is what was dropped here plus what the kernel dropped. Without the
    filter, junk costs one recv and a byte test."""

    guard: KernelGuard
    _dropped_here = 0  # junk and datagrams over the shares
    _ready = None  # a select.poll on the socket (none where the platform has no poll(2))

    @property
    def dropped(self) -> int:
        return self._dropped_here + self.guard.kernel_dropped

    @dropped.setter
    def dropped(self, value: int) -> None:  # the base class's field (0 at construction)
        guard = getattr(self, "guard", None)
        self._dropped_here = value - (guard.kernel_dropped if guard is not None else 0)

    def _watch(self, sock: socket.socket) -> None:
        if hasattr(select, "poll"):
            self._ready = select.poll()
            self._ready.register(sock, select.POLLIN)

    def _nothing_waiting(self, now_s: float) -> bool:
        """True if poll(2) sees nothing on the socket (then the flood guard's rate window may
        still move on); False if something is waiting or there is no poll(2)."""
        if self._ready is None or self._ready.poll(0):
            return False
        if now_s - self.guard.window_start >= WINDOW_S:
            self.guard.observe({}, now_s)
        return True

    def _read(self, sock: socket.socket, now_s: float) -> list[tuple[bytes, object]]:
        """What is waiting; the caller has seen the socket ready (or has no poll(2))."""
        out = []
        shares: dict[object, int] = {}
        seen: dict[object, int] = {}
        recvfrom = sock.recvfrom
        for _ in range(MAX_READS_PER_POLL):
            try:
                data, addr = recvfrom(65535)
            except ConnectionRefusedError:  # udpout with nobody listening yet: ICMP bounce
                continue
            except OSError:  # BlockingIOError: nothing more waiting
                break
            seen[addr] = seen.get(addr, 0) + 1
            if not data or data[0] not in MAVLINK_MAGIC:
                self._dropped_here += 1
                continue
            n = shares.get(addr, 0)
            if n >= MAX_DATAGRAMS_PER_PEER or len(out) >= MAX_DATAGRAMS_PER_POLL:
                self._dropped_here += 1
                continue
            shares[addr] = n + 1
            out.append((data, addr))
        self.guard.observe(seen, now_s)
        return out


class UdpOut(_UdpReader, Transport):
    def __init__(self, ep: Endpoint) -> None:
        super().__init__(ep)
        self.sock = _udp_socket()
        self.guard = KernelGuard(self.sock)
        self._watch(self.sock)
        try:
            self.addr = (socket.gethostbyname(ep.host), ep.port)
        except OSError as exc:
            raise TransportError(f"{ep}: cannot resolve {ep.host}: {exc}") from None
        self.sock.connect(self.addr)
        self._peers[self.addr] = 0.0

    def recv(self, now_s: float) -> list[Datagram]:
        if self._nothing_waiting(now_s):
            return []
        return [Datagram(data, self.addr) for data, _ in self._read(self.sock, now_s)]

    def send(self, data: bytes) -> None:
        try:
            self.sock.send(data)
        except OSError:  # nobody listening (ICMP refused) or a full buffer: drop
            self.send_errors += 1

    def close(self) -> None:
        self.sock.close()


class UdpIn(_UdpReader, Transport):
    """Bound without SO_REUSEADDR: a port another socket holds (even one that set
    SO_REUSEADDR, as pymavlink's udpin does) is refused instead of silently shared. Peers are
    learnt from what arrives, as pymavlink's udpin `clients`, except a sender the kernel guard
    throttles: while it floods it is not a peer (no telemetry is sent to it and it holds none of
    the MAX_UDP_PEERS slots); once freed, its next datagram makes it one again."""

    def __init__(self, ep: Endpoint) -> None:
        super().__init__(ep)
        self.sock = _udp_socket()
        try:
            self.sock.bind((ep.host, ep.port))
        except OSError as exc:
            self.sock.close()
            why = exc.strerror or exc
            if exc.errno == errno.EADDRINUSE:
                why = "port in use by another program (sharing a UDP port, e.g. through SO_REUSEADDR, is refused)"
            raise TransportError(f"{ep}: cannot bind: {why}") from None
        self.guard = KernelGuard(self.sock)
        self._watch(self.sock)

    def recv(self, now_s: float) -> list[Datagram]:
        out = []
        got = () if self._nothing_waiting(now_s) else self._read(self.sock, now_s)
        throttled = self.guard.throttled
        for data, addr in got:
            if addr in throttled:  # a flooder: heard, but not sent the telemetry nor given a slot
                self._peers.pop(addr, None)
            elif addr in self._peers or len(self._peers) < MAX_UDP_PEERS:
                self._peers[addr] = now_s
            out.append(Datagram(data, addr))
        for addr, seen in list(self._peers.items()):
            if now_s - seen > PEER_TIMEOUT_S:
                del self._peers[addr]
        return out

    def send(self, data: bytes) -> None:
        for addr in self._peers:
            try:
                self.sock.sendto(data, addr)
            except OSError:
                self.send_errors += 1

    def close(self) -> None:
        self.sock.close()


MAX_BACKLOG_BYTES = (
    64 * 1024
)  # per TCP peer; beyond it whole frames are dropped (a stalled client within 6 sim s, test_tcp_stall)


class _StreamWriter:
    """Writes frames to non-blocking stream sockets without ever cutting one: what a short
    send() leaves is kept and sent first next time; when a slow reader's backlog is full, new
    frames are dropped whole (counted in `dropped`)."""

    def __init__(self) -> None:
        self.backlog: dict[socket.socket, bytearray] = {}
        self.dropped = 0

    def write(self, c: socket.socket, data: bytes) -> None:
        """Raises OSError (not EAGAIN) when the peer is gone."""
        buf = self.backlog.get(c)
        if buf:
            self.flush(c)
            buf = self.backlog.get(c)
        if buf:
            if len(buf) + len(data) > MAX_BACKLOG_BYTES:
                self.dropped += 1
                return
            buf += data
            return
        try:
            n = c.send(data)
        except BlockingIOError:
            n = 0
        if n < len(data):
            self.backlog[c] = bytearray(data[n:])

    def flush(self, c: socket.socket) -> None:
        buf = self.backlog.get(c)
        while buf:
            try:
                n = c.send(buf)
            except BlockingIOError:
                return
            del buf[:n]
        self.backlog.pop(c, None)

    def forget(self, c: socket.socket) -> None:
        self.backlog.pop(c, None)


class TcpIn(Transport):
    def __init__(self, ep: Endpoint) -> None:
        super().__init__(ep, stream=True)
        self.writer = _StreamWriter()
        self.listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.listener.bind((ep.host, ep.port))
        except OSError as exc:
            self.listener.close()
            raise TransportError(f"{ep}: cannot listen: {exc.strerror or exc}") from None
        self.listener.listen(4)
        self.listener.setblocking(False)

    def recv(self, now_s: float) -> list[Datagram]:
        for _ in range(MAX_TCP_CLIENTS):
            try:
                c, addr = self.listener.accept()
            except (BlockingIOError, OSError):
                break
            if len(self._peers) >= MAX_TCP_CLIENTS:
                c.close()  # full: refuse rather than starve the others
                self.dropped += 1
                continue
            c.setblocking(False)
            c.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._peers[c] = addr
        out = []
        for c in list(self._peers):
            try:
                self.writer.flush(c)  # what a short send left, before anything new
            except OSError:
                self._drop(c)
                continue
            budget = MAX_BYTES_PER_POLL  # a fast sender waits for the next poll
            while budget > 0:
                try:
                    data = c.recv(min(budget, 65535))
                except BlockingIOError:
                    break
                except OSError:
                    data = b""
                if not data:
                    self._drop(c)
                    break
                budget -= len(data)
                out.append(Datagram(data, c))
        return out

    def _drop(self, c: socket.socket) -> None:
        self._peers.pop(c, None)
        self.writer.forget(c)
        c.close()

    def send(self, data: bytes) -> None:
        for c in list(self._peers):
            before = self.writer.dropped
            try:
                self.writer.write(c, data)
            except OSError:
                self._drop(c)
                continue
            self.send_errors += self.writer.dropped - before  # slow client: whole frames dropped

    def close(self) -> None:
        for c in list(self._peers):
            self._drop(c)
        self.listener.close()


class TcpOut(Transport):
    def __init__(self, ep: Endpoint) -> None:
        super().__init__(ep, stream=True)
        self.writer = _StreamWriter()
        self.sock = socket.create_connection((ep.host, ep.port), timeout=5.0)
        self.sock.setblocking(False)
        self._peers[self.sock] = (ep.host, ep.port)

    def recv(self, now_s: float) -> list[Datagram]:
        out = []
        budget = MAX_BYTES_PER_POLL
        while budget > 0:
            try:
                data = self.sock.recv(min(budget, 65535))
            except OSError:  # BlockingIOError: nothing more now
                return out
            if not data:
                return out
            budget -= len(data)
            out.append(Datagram(data, self.sock))
        return out

    def send(self, data: bytes) -> None:
        before = self.writer.dropped
        try:
            self.writer.write(self.sock, data)
        except OSError:
            self.send_errors += 1
        self.send_errors += self.writer.dropped - before

    def close(self) -> None:
        self.sock.close()


class MemoryTransport(Transport):
    """In-process transport for unit tests: `inject` what a GCS would send, read `sent`."""

    def __init__(self, name: str = "memory") -> None:
        super().__init__(Endpoint("memory", name, 0))
        self.inbox: list[Datagram] = []
        self.sent: list[bytes] = []
        self._peers["gcs"] = 0.0

    def inject(self, data: bytes, peer: object = "gcs") -> None:
        self.inbox.append(Datagram(data, peer))

    def recv(self, now_s: float) -> list[Datagram]:
        out, self.inbox = self.inbox, []
        return out

    def send(self, data: bytes) -> None:
        self.sent.append(data)
