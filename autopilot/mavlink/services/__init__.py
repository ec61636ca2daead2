"""One service per MAVLink microservice. Each has `handlers()` (message type -> callable)
and `tick(now_us)` for periodic work."""
from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink2


class Service:
    def __init__(self, server, vehicle) -> None:
        self.server = server
        self.vehicle = vehicle

    def handlers(self) -> dict:
        return {}

    def tick(self, now_us: int) -> None:
        pass

    # helpers shared by services
    def statustext(self, severity: int, text: str, link=None) -> None:
        msg = mavlink2.MAVLink_statustext_message(severity, text[:50].encode("ascii", "replace"))
        if link is None:
            self.server.broadcast(msg)
        else:
            link.send(msg)

    def time_boot_ms(self) -> int:
        return self.server.now_us // 1000
