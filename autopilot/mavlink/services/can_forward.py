"""CAN over MAVLink (MAVCAN), as ArduPilot does it: MAV_CMD_CAN_FORWARD with param1 = bus
(1 = the first bus, 0 = stop) makes the vehicle forward every frame on its CAN bus as CAN_FRAME
messages to the requester on that link. The request must be refreshed (the dronecan mavcan
driver sends it every second); forwarding stops FORWARD_TIMEOUT_S wall seconds after the last.
CAN_FRAMEs sent to the vehicle are counted and not put on the bus: the mirror is a sink."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.services import Service

m = mavlink2
MAV_CMD_CAN_FORWARD = mavlink2.MAV_CMD_CAN_FORWARD
FORWARD_TIMEOUT_S = 5.0
EXTENDED_ID_FLAG = 0x80000000


class CanForwardService(Service):
    """MAV_CMD_CAN_FORWARD: the mirror's CAN frames sent as CAN_FRAME to each GCS that asked."""

    def __init__(self, server, vehicle, mirror, commands) -> None:
        super().__init__(server, vehicle)
        self.mirror = mirror
        self.forwards: dict[int, tuple[int, int, float]] = {}  # link index -> (sys, comp, wall_s)
        self.frames_forwarded = 0
        self.frames_from_gcs = 0
        commands.register(MAV_CMD_CAN_FORWARD, self._on_forward)
        mirror.listeners.append(self._on_frame)

    def handlers(self) -> dict:
        return {"CAN_FRAME": self._on_can_frame}

    def _on_forward(self, link, p, is_int):
        bus = p[0]
        if not math.isfinite(bus) or bus != int(bus) or bus < 0:
            return m.MAV_RESULT_DENIED, "CAN forward: bus must be 0 (stop) or 1"
        if bus == 0:
            self.forwards.pop(link.index, None)
            return m.MAV_RESULT_ACCEPTED, None
        if bus != 1:
            return m.MAV_RESULT_DENIED, f"CAN forward: no bus {int(bus)} (this vehicle has bus 1)"
        first = link.index not in self.forwards
        req = self.server.current_msg
        self.forwards[link.index] = (req.get_srcSystem(), req.get_srcComponent(), self.server.wall_s)
        return m.MAV_RESULT_ACCEPTED, "CAN forwarding on bus 1" if first else None

    def _on_can_frame(self, link, msg) -> None:
        self.frames_from_gcs += 1

    def _on_frame(self, frame) -> None:
        if not self.forwards:
            return
        can_id = frame.arbitration_id | (EXTENDED_ID_FLAG if frame.is_extended_id else 0)
        data = bytes(frame.data)
        payload = list(data + bytes(8 - len(data)))
        for idx, (sysid, compid, _t) in self.forwards.items():
            self.server.links[idx].send(m.MAVLink_can_frame_message(sysid, compid, 0, len(data), can_id, payload))
            self.frames_forwarded += 1

    def tick(self, now_us: int) -> None:
        """Stop forwarding to a GCS that has not renewed its request within FORWARD_TIMEOUT_S."""
        w = self.server.wall_s
        for idx in [i for i, (_s, _c, t) in self.forwards.items() if w - t > FORWARD_TIMEOUT_S]:
            del self.forwards[idx]
