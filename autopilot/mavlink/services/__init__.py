"""One service per MAVLink microservice. Each has `handlers()` (message type -> callable)
and `tick(now_us)` for periodic work, which the server skips while the poll's time is before
the service's `wake_us` (0: every poll; a service that sets it later resets it to 0 when new
work comes in; the server resets it when a link is added)."""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

NEVER = 1 << 62  # a simulated time (us) no flight reaches


class Service:
    wake_us = 0

    def __init__(self, server, vehicle) -> None:
        self.server = server
        self.vehicle = vehicle

    def handlers(self) -> dict:
        return {}

    def tick(self, now_us: int) -> None:
        pass

    # helpers shared by services
    def statustext(self, severity: int, text: str, link=None) -> None:
        """STATUSTEXT; a text longer than 50 characters goes out in 50-character chunks with a
        shared non-zero `id` and counting `chunk_seq` (MAVLink 2), which GCSs join again."""
        raw = text.encode("ascii", "replace")[:200]
        chunks = [raw[i : i + 50] for i in range(0, len(raw), 50)] or [b""]
        ident = 0
        if len(chunks) > 1:
            ident = getattr(self.server, "_statustext_id", 0) % 65535 + 1
            self.server._statustext_id = ident
        for k, chunk in enumerate(chunks):
            msg = mavlink2.MAVLink_statustext_message(severity, chunk, ident, k)
            if link is None:
                self.server.broadcast(msg)
            else:
                link.send(msg)

    def time_boot_ms(self) -> int:
        return self.server.now_us // 1000
