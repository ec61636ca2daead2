"""A flood is dropped in the kernel, before it costs the loop a recv() (issue 13, point 5).

On Linux a classic BPF socket filter (SO_ATTACH_FILTER) is attached to every UDP socket of the
vehicle: a datagram whose payload is shorter than the smallest MAVLink frame (8 bytes, v1 with
no payload) or does not start with a MAVLink magic byte (0xFD v2, 0xFE v1) never reaches the
socket buffer, so junk neither takes the loop's time nor crowds out a GCS's requests when the
buffer is full. A sender that goes on past FLOOD_RATE datagrams per second (no GCS sends a tenth
of that) is throttled in the same filter: one of its datagrams in THROTTLE_SAMPLE is let through,
at random (SKF_AD_RANDOM), so that the vehicle still sees it and lifts the throttle when it has
calmed down. What the kernel drops (filtered, throttled, buffer overflow) is read with
SO_MEMINFO (SK_MEMINFO_DROPS) when it is asked for (`KernelGuard.kernel_dropped`, which the
transport's `dropped` and so SYS_STATUS read), not at every poll.

Elsewhere (or when the kernel refuses the filter) `KernelGuard.active` is False and the
transport's user-space checks and shares do the same job at the cost of one recv per datagram."""

from __future__ import annotations

import ctypes
import math
import socket
import struct
import sys

SO_ATTACH_FILTER = getattr(socket, "SO_ATTACH_FILTER", 26)
SO_MEMINFO = getattr(socket, "SO_MEMINFO", 55)
SK_MEMINFO_DROPS = 8  # index of the drop counter in SO_MEMINFO's u32 array
MIN_FRAME = 8  # bytes: a MAVLink v1 frame with an empty payload (v2 needs 12)
UDP_HEADER = 8  # a UDP socket's filter sees the UDP header before the payload
FLOOD_RATE = 2000.0  # datagrams per second (of the transport's clock) from one sender
THROTTLE_SAMPLE = 256  # a throttled sender gets one datagram in this many through (a power of 2)
MAX_THROTTLED = 8  # senders throttled at once (keeps the program short)
WINDOW_S = 1.0  # rate window

# classic BPF opcodes (linux/filter.h)
_LD_W_ABS, _LD_H_ABS, _LD_B_ABS, _LD_W_LEN = 0x20, 0x28, 0x30, 0x80
_JEQ, _JGE, _JSET, _RET = 0x15, 0x35, 0x45, 0x06
_SKF_AD_RANDOM = -0x1000 + 56  # SKF_AD_OFF + SKF_AD_RANDOM: a random u32
_SKF_NET_IP_SRC = -0x100000 + 12  # SKF_NET_OFF + the IPv4 source address
_ACCEPT, _DROP = 0xFFFFFFFF, 0


def _ins(code: int, jt: int, jf: int, k: int) -> bytes:
    return struct.pack("HBBI", code, jt, jf, k & 0xFFFFFFFF)


def filter_program(throttled: list[tuple[str, int]] = ()) -> bytes:
    """The BPF program: a random 1/THROTTLE_SAMPLE of each throttled (ipv4, port) sender, then
    only datagrams that can be MAVLink."""
    out = []
    for host, port in throttled:
        ip = struct.unpack("!I", socket.inet_aton(host))[0]
        out += [
            _ins(_LD_H_ABS, 0, 0, 0),  # UDP source port
            _ins(_JEQ, 0, 5, port),  # not this sender: the next block
            _ins(_LD_W_ABS, 0, 0, _SKF_NET_IP_SRC),
            _ins(_JEQ, 0, 3, ip),
            _ins(_LD_W_ABS, 0, 0, _SKF_AD_RANDOM),
            _ins(_JSET, 0, 1, THROTTLE_SAMPLE - 1),  # any low bit set: drop
            _ins(_RET, 0, 0, _DROP),
        ]
    out += [
        _ins(_LD_W_LEN, 0, 0, 0),
        _ins(_JGE, 0, 4, UDP_HEADER + MIN_FRAME),
        _ins(_LD_B_ABS, 0, 0, UDP_HEADER),  # the first payload byte
        _ins(_JEQ, 1, 0, 0xFD),
        _ins(_JEQ, 0, 1, 0xFE),
        _ins(_RET, 0, 0, _ACCEPT),
        _ins(_RET, 0, 0, _DROP),
    ]
    return b"".join(out)


def attach(sock: socket.socket, throttled: list[tuple[str, int]] = ()) -> bool:
    """Attach (or replace) the filter; False where the platform or kernel refuses it."""
    if not sys.platform.startswith("linux"):
        return False
    prog = filter_program(throttled)
    buf = ctypes.create_string_buffer(prog, len(prog))  # the kernel copies it during the call
    fprog = struct.pack("HP", len(prog) // 8, ctypes.addressof(buf))
    try:
        sock.setsockopt(socket.SOL_SOCKET, SO_ATTACH_FILTER, fprog)
    except OSError:
        return False
    return True


def kernel_drops(sock: socket.socket) -> int | None:
    """The socket's drop counter (filtered + overflowed datagrams), None where not readable."""
    try:
        info = sock.getsockopt(socket.SOL_SOCKET, SO_MEMINFO, 4 * (SK_MEMINFO_DROPS + 1))
    except OSError:
        return None
    if len(info) < 4 * (SK_MEMINFO_DROPS + 1):
        return None
    return struct.unpack_from("I", info, 4 * SK_MEMINFO_DROPS)[0]


class KernelGuard:
    """The filter of one UDP socket and the throttling of its flooders. `observe()` takes the
    datagrams read per sender in one poll (`{}` for a poll that read none); `kernel_dropped`
    is what the kernel dropped since the socket was opened, read from the socket when asked
    (the last count once the socket is closed)."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.active = attach(sock)
        self.throttled: set[tuple[str, int]] = set()
        self.throttles = 0  # times a sender was throttled
        self._kernel_dropped = 0
        self._drops = kernel_drops(sock) if self.active else None
        self._counts: dict[object, int] = {}
        # when the rate window began: -inf before the first poll, inf without a filter (no window)
        self.window_start = -math.inf if self.active else math.inf

    @property
    def kernel_dropped(self) -> int:
        if self._drops is not None:
            now = kernel_drops(self.sock)
            if now is not None:  # the u32 counter may wrap between two reads
                self._kernel_dropped += (now - self._drops) & 0xFFFFFFFF
                self._drops = now
        return self._kernel_dropped

    def observe(self, per_sender: dict[object, int], now_s: float) -> None:
        if not self.active:
            return
        if self.window_start == -math.inf:
            self.window_start = now_s
        changed = False
        for addr, n in per_sender.items():
            c = self._counts.get(addr, 0) + n
            self._counts[addr] = c
            if (
                addr not in self.throttled
                and c > FLOOD_RATE * WINDOW_S
                and len(self.throttled) < MAX_THROTTLED
                and _ipv4(addr)
            ):
                self.throttled.add(addr)  # at once: the buffer must not fill meanwhile
                self.throttles += 1
                changed = True
        elapsed = now_s - self.window_start
        if elapsed >= WINDOW_S:
            for addr in list(self.throttled):
                if self._counts.get(addr, 0) * THROTTLE_SAMPLE < 0.5 * FLOOD_RATE * elapsed:
                    self.throttled.discard(addr)  # calmed down
                    changed = True
            self._counts.clear()
            self.window_start = now_s
        if changed and not attach(self.sock, sorted(self.throttled)):
            self.throttled.clear()


def _ipv4(addr: object) -> bool:
    if not (isinstance(addr, tuple) and len(addr) == 2 and isinstance(addr[1], int)):
        return False
    try:
        socket.inet_aton(addr[0])
    except (OSError, TypeError):
        return False
    return True
