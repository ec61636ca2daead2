"""A seeded UDP link impairer between a vehicle and a GCS, with real sockets:

    python -m gcs_tools.linkproxy --listen 14560 --gcs 14550 --loss 0.3 --dup 0.1 \\
        --reorder 0.1 --delay-ms 40 --seed 7 --duration 120

The vehicle sends to 127.0.0.1:LISTEN (`--mavlink udpout:127.0.0.1:LISTEN`); the proxy
forwards each datagram to the GCS at 127.0.0.1:GCS, and what the GCS sends back (to the
proxy's own socket) to the vehicle's last address. Each direction has its own RNG seeded
from --seed. Unlike the vehicle's built-in `?loss=` faults (simulated time, reproducible
tlogs), delays here are in wall time, as a radio's are; the packet fates are the same for
the same seed and packet order. Loopback only; stops after --duration s or on SIGTERM, and
prints its counts to stderr."""

from __future__ import annotations

import argparse
import heapq
import random
import select
import signal
import socket
import sys
import time
from dataclasses import dataclass


@dataclass
class Lane:
    loss: float
    dup: float
    reorder: float
    delay_s: float
    reorder_s: float
    rng: random.Random
    passed: int = 0
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0

    def fates(self, now: float) -> list[float]:
        """Wall times at which the copies of one datagram leave ([] = lost)."""
        lost, dup, late = (
            self.rng.random() < self.loss,
            self.rng.random() < self.dup,
            self.rng.random() < self.reorder,
        )
        if lost:
            self.dropped += 1
            return []
        due = now + self.delay_s + (self.reorder_s if late else 0.0)
        self.reordered += late
        self.duplicated += dup
        self.passed += 1
        return [due, due] if dup else [due]


def run(listen_port: int, gcs_port: int, lanes: tuple[Lane, Lane], duration_s: float, stop=lambda: False) -> None:
    up, down = lanes  # vehicle -> GCS, GCS -> vehicle
    vsock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    vsock.bind(("127.0.0.1", listen_port))
    gsock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gsock.bind(("127.0.0.1", 0))
    vsock.setblocking(False)
    gsock.setblocking(False)
    gcs_addr = ("127.0.0.1", gcs_port)
    vehicle_addr = None
    heap: list[tuple[float, int, socket.socket, object, bytes]] = []
    n = 0
    end = time.monotonic() + duration_s
    try:
        while not stop() and time.monotonic() < end:
            now = time.monotonic()
            timeout = max(0.0, min(0.05, heap[0][0] - now)) if heap else 0.05
            ready, _, _ = select.select([vsock, gsock], [], [], timeout)
            now = time.monotonic()
            for s in ready:
                for _ in range(256):  # bounded per wake-up
                    try:
                        data, addr = s.recvfrom(65535)
                    except BlockingIOError:
                        break
                    if s is vsock:
                        vehicle_addr = addr
                        target, lane, out = gcs_addr, up, gsock
                    else:
                        if vehicle_addr is None:
                            break
                        target, lane, out = vehicle_addr, down, vsock
                    for due in lane.fates(now):
                        heapq.heappush(heap, (due, n, out, target, data))
                        n += 1
            while heap and heap[0][0] <= time.monotonic():
                _, _, out, target, data = heapq.heappop(heap)
                try:
                    out.sendto(data, target)
                except OSError:
                    pass  # nobody listening yet: a radio would lose it too
    finally:
        vsock.close()
        gsock.close()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m gcs_tools.linkproxy", description=__doc__.split("\n\n")[0])
    p.add_argument("--listen", type=int, required=True, help="port the vehicle sends to")
    p.add_argument("--gcs", type=int, required=True, help="port the GCS listens on (udpin)")
    for name in ("loss", "dup", "reorder"):
        p.add_argument(f"--{name}", type=float, default=0.0, help=f"{name} probability per datagram")
    p.add_argument("--delay-ms", type=float, default=0.0)
    p.add_argument("--reorder-ms", type=float, default=60.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--duration", type=float, default=300.0, help="stop after this many wall s")
    a = p.parse_args(argv)
    for name in ("loss", "dup", "reorder"):
        if not 0.0 <= getattr(a, name) <= 1.0:
            p.error(f"--{name} must be in 0..1")
    if not 0 < a.duration <= 3600:
        p.error("--duration must be in (0, 3600] s")
    lanes = tuple(
        Lane(a.loss, a.dup, a.reorder, a.delay_ms / 1000, a.reorder_ms / 1000, random.Random(a.seed * 2 + k))
        for k in (1, 2)
    )
    stopping = []
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(1))
    try:
        run(a.listen, a.gcs, lanes, a.duration, stop=lambda: bool(stopping))
    except KeyboardInterrupt:
        pass
    for label, lane in zip(("vehicle->gcs", "gcs->vehicle"), lanes):
        print(
            f"linkproxy {label}: passed {lane.passed}, dropped {lane.dropped}, "
            f"duplicated {lane.duplicated}, reordered {lane.reordered}",
            file=sys.stderr,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
