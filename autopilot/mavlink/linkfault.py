"""Link impairment you can ask for: seeded packet loss, duplication, reordering and latency on
one MAVLink endpoint, in both directions, scheduled on the simulated clock.

Asked for with a query string on the endpoint, e.g.

    --mavlink "udpout:127.0.0.1:14550?loss=0.3&dup=0.1&reorder=0.1&delay_ms=80&seed=7"

Keys (all optional): `loss`, `dup`, `reorder` (probabilities 0..1, per packet and per
direction), `delay_ms` (latency added to every packet, simulated ms), `reorder_ms` (extra
latency of a reordered packet, so that later packets overtake it; default 60), `seed`
(default 0), `dir` (`both`, `in` = GCS to vehicle only, `out` = vehicle to GCS only).

Each direction draws from its own RNG seeded from `seed`, one draw sequence per packet, and
a delayed packet is released at the first MAVLink poll whose simulated time has reached its
due time. So the vehicle's outgoing stream, and with it the tlog, is the same at any speedup
for the same seed and inputs. Only datagram endpoints (udpin, udpout) take impairments: a TCP
stream cannot lose or reorder packets, and dropping bytes of it would corrupt framing instead."""

from __future__ import annotations

import heapq
import random
from dataclasses import dataclass, fields
from urllib.parse import parse_qsl

from autopilot.mavlink.transport import Datagram, Transport, TransportError

DIRECTIONS = ("both", "in", "out")


@dataclass(frozen=True)
class LinkFaults:
    loss: float = 0.0
    dup: float = 0.0
    reorder: float = 0.0
    delay_ms: float = 0.0
    reorder_ms: float = 60.0
    seed: int = 0
    dir: str = "both"

    def __post_init__(self) -> None:
        for name in ("loss", "dup", "reorder"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise TransportError(f"link fault {name}={v:g}: a probability must be in 0..1")
        for name in ("delay_ms", "reorder_ms"):
            v = getattr(self, name)
            if not 0.0 <= v <= 60_000.0:
                raise TransportError(f"link fault {name}={v:g}: must be 0..60000 ms")
        if self.dir not in DIRECTIONS:
            raise TransportError(f"link fault dir={self.dir!r}: expected one of {', '.join(DIRECTIONS)}")

    @property
    def active(self) -> bool:
        return bool(self.loss or self.dup or self.reorder or self.delay_ms)

    def applies(self, direction: str) -> bool:
        return self.dir in ("both", direction)

    def __str__(self) -> str:
        return "&".join(
            f"{f.name}={getattr(self, f.name):g}" if f.name != "dir" else f"dir={self.dir}"
            for f in fields(self)
            if getattr(self, f.name) != f.default
        )


def parse_faults(query: str) -> LinkFaults:
    """`loss=0.3&dup=0.1...` -> LinkFaults; TransportError names a bad key or value."""
    known = {f.name: f.type for f in fields(LinkFaults)}
    kw: dict[str, object] = {}
    for key, value in parse_qsl(query, keep_blank_values=True, strict_parsing=False):
        if key not in known:
            raise TransportError(f"unknown link fault {key!r}: expected {', '.join(known)}")
        try:
            kw[key] = value if key == "dir" else (int(value) if key == "seed" else float(value))
        except ValueError:
            raise TransportError(f"link fault {key}={value!r} is not a number") from None
    return LinkFaults(**kw)


@dataclass
class FaultStats:
    passed: int = 0
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0


class _Lane:
    """One direction: decides each packet's fate and holds the delayed ones in a heap."""

    def __init__(self, faults: LinkFaults, seed: int, enabled: bool) -> None:
        self.f = faults
        self.enabled = enabled
        self.rng = random.Random(seed)
        self.heap: list[tuple[int, int, object]] = []
        self.n = 0
        self.stats = FaultStats()

    def admit(self, item, now_us: int) -> list[int]:
        """Due times (sim us) of the copies of `item` that survive: [] dropped, 1 or 2 copies."""
        if not self.enabled:
            self.stats.passed += 1
            return [now_us]
        r = self.rng
        lost, dup, late = r.random() < self.f.loss, r.random() < self.f.dup, r.random() < self.f.reorder
        if lost:
            self.stats.dropped += 1
            return []
        due = now_us + int(self.f.delay_ms * 1000)
        if late:
            self.stats.reordered += 1
            due += int(self.f.reorder_ms * 1000)
        out = [due]
        if dup:
            self.stats.duplicated += 1
            out.append(due)
        self.stats.passed += 1
        return out

    def push(self, due_us: int, item) -> None:
        heapq.heappush(self.heap, (due_us, self.n, item))
        self.n += 1

    def pop_due(self, now_us: int) -> list:
        out = []
        while self.heap and self.heap[0][0] <= now_us:
            out.append(heapq.heappop(self.heap)[2])
        return out


class ImpairedTransport(Transport):
    """Wraps a datagram transport; `advance(now_us)` (called by the server every poll)
    sets the simulated time and releases the outgoing packets that are due."""

    def __init__(self, inner: Transport, faults: LinkFaults) -> None:
        if inner.stream:
            raise TransportError(f"{inner.endpoint}: link faults apply to udpin/udpout endpoints only")
        super().__init__(inner.endpoint)
        self.inner = inner
        self.faults = faults
        self.now_us = 0
        self.rx = _Lane(faults, faults.seed * 2 + 1, faults.applies("in"))
        self.tx = _Lane(faults, faults.seed * 2 + 2, faults.applies("out"))

    @property
    def dropped(self) -> int:
        """The socket's drops plus the packets this impairment lost on the way in."""
        return self.inner.dropped + self.rx.stats.dropped if hasattr(self, "rx") else 0

    @dropped.setter
    def dropped(self, value: int) -> None:  # the base class's field; counted by the parts
        pass

    def has_peer(self) -> bool:
        return self.inner.has_peer()

    def advance(self, now_us: int) -> None:
        self.now_us = now_us
        self.inner.advance(now_us)
        for data in self.tx.pop_due(now_us):
            self.inner.send(data)

    def recv(self, now_s: float) -> list[Datagram]:
        for dg in self.inner.recv(now_s):
            for due in self.rx.admit(dg, self.now_us):
                self.rx.push(due, dg)
        return self.rx.pop_due(self.now_us)

    def send(self, data: bytes) -> None:
        for due in self.tx.admit(data, self.now_us):
            if due <= self.now_us:
                self.inner.send(data)
            else:
                self.tx.push(due, data)

    def close(self) -> None:
        self.inner.close()
