"""Mission microservice: upload (MISSION_COUNT -> MISSION_REQUEST per item, as ArduPilot
asks, answered by MISSION_ITEM_INT or MISSION_ITEM -> MISSION_ACK), download (answering
both MISSION_REQUEST_INT and MISSION_REQUEST), clear, set current, and the progress
messages MISSION_CURRENT and MISSION_ITEM_REACHED. Item 0 is home. An upload is committed
only when complete and valid; a refused item leaves the stored mission as it was."""
from __future__ import annotations

from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot import mission as mi
from autopilot.mavlink.services import Service

m = mavlink2
RETRY_WALL_S = 1.0
TIMEOUT_WALL_S = 8.0
MAX_ITEMS = 700


@dataclass
class Upload:
    link: object
    sysid: int
    compid: int
    count: int
    items: list = field(default_factory=list)
    last_wall_s: float = 0.0        # last request sent
    progress_wall_s: float = 0.0    # last item received (or the count)


class MissionService(Service):
    def __init__(self, server, vehicle) -> None:
        super().__init__(server, vehicle)
        self.upload: Upload | None = None

    def handlers(self) -> dict:
        return {"MISSION_COUNT": self._on_count, "MISSION_ITEM_INT": self._on_item,
                "MISSION_ITEM": self._on_item, "MISSION_REQUEST_LIST": self._on_request_list,
                "MISSION_REQUEST_INT": self._on_request, "MISSION_REQUEST": self._on_request,
                "MISSION_CLEAR_ALL": self._on_clear, "MISSION_SET_CURRENT": self._on_set_current,
                "MISSION_ACK": lambda link, msg: None}

    def _ack(self, link, msg, result: int, mission_type: int = 0) -> None:
        link.send(m.MAVLink_mission_ack_message(msg.get_srcSystem(), msg.get_srcComponent(), result,
                                                mission_type))

    @staticmethod
    def _mtype(msg) -> int:
        return getattr(msg, "mission_type", 0) or 0

    # -- upload ------------------------------------------------------------------------------
    def _on_count(self, link, msg) -> None:
        if self._mtype(msg) != m.MAV_MISSION_TYPE_MISSION:
            self._ack(link, msg, m.MAV_MISSION_UNSUPPORTED, self._mtype(msg))
            return
        up = self.upload
        if up is not None and (up.sysid, up.compid) != (msg.get_srcSystem(), msg.get_srcComponent()):
            self._ack(link, msg, m.MAV_MISSION_DENIED)
            self.statustext(m.MAV_SEVERITY_WARNING, "Mission upload in progress from another GCS", link)
            return
        if msg.count > MAX_ITEMS:
            self._ack(link, msg, m.MAV_MISSION_NO_SPACE)
            return
        if msg.count == 0:
            self._clear(link, msg)
            return
        w = self.server.wall_s
        self.upload = Upload(link, msg.get_srcSystem(), msg.get_srcComponent(), msg.count,
                             last_wall_s=w, progress_wall_s=w)
        self._request_next()

    def _request_next(self) -> None:
        up = self.upload
        up.last_wall_s = self.server.wall_s
        up.link.send(m.MAVLink_mission_request_message(up.sysid, up.compid, len(up.items), 0))

    def _on_item(self, link, msg) -> None:
        up = self.upload
        if up is None or (up.sysid, up.compid) != (msg.get_srcSystem(), msg.get_srcComponent()):
            return                                    # stray item: nothing is being uploaded
        if self._mtype(msg) != 0:
            return
        if msg.seq != len(up.items):
            self._ack(link, msg, m.MAV_MISSION_INVALID_SEQUENCE)
            return
        item = self._to_item(msg)
        if msg.seq > 0:
            try:
                self.vehicle.validate_item(item)
            except mi.MissionItemError as exc:
                self.upload = None
                self.statustext(m.MAV_SEVERITY_WARNING, f"Mission rejected: {exc}", link)
                self._ack(link, msg, exc.result)
                return
        up.items.append(item)
        up.progress_wall_s = self.server.wall_s
        if len(up.items) < up.count:
            self._request_next()
            return
        self.upload = None
        v = self.vehicle
        items = up.items
        items[0] = self._home_item()
        v.set_mission(items)
        self._ack(link, msg, m.MAV_MISSION_ACCEPTED)
        self.statustext(m.MAV_SEVERITY_INFO, f"Flight plan received: {len(items) - 1} items", link)

    @staticmethod
    def _to_item(msg) -> mi.MissionItem:
        if msg.get_type() == "MISSION_ITEM_INT":
            lat, lon = msg.x * 1e-7, msg.y * 1e-7
        else:
            lat, lon = float(msg.x), float(msg.y)
        frame = {mi.FRAME_GLOBAL: mi.FRAME_GLOBAL_INT,
                 mi.FRAME_GLOBAL_RELATIVE_ALT: mi.FRAME_GLOBAL_RELATIVE_ALT_INT}.get(msg.frame, msg.frame)
        return mi.normalise_item(mi.MissionItem(msg.seq, msg.command, frame, msg.param1, msg.param2, msg.param3,
                                                msg.param4, lat, lon, float(msg.z), msg.current, msg.autocontinue))

    def _home_item(self) -> mi.MissionItem:
        h = self.vehicle.home or (0.0, 0.0, 0.0)
        return mi.MissionItem(0, mi.NAV_WAYPOINT, mi.FRAME_GLOBAL_INT, lat_deg=h[0], lon_deg=h[1], alt_m=h[2])

    # -- download ----------------------------------------------------------------------------
    def _on_request_list(self, link, msg) -> None:
        if self._mtype(msg) != 0:
            link.send(m.MAVLink_mission_count_message(msg.get_srcSystem(), msg.get_srcComponent(), 0,
                                                      self._mtype(msg)))
            return
        n = len(self.vehicle.mission_items) or 1          # there is always a home item
        link.send(m.MAVLink_mission_count_message(msg.get_srcSystem(), msg.get_srcComponent(), n, 0))

    def _on_request(self, link, msg) -> None:
        if self._mtype(msg) != 0:
            self._ack(link, msg, m.MAV_MISSION_UNSUPPORTED, self._mtype(msg))
            return
        items = self.vehicle.mission_items or [self._home_item()]
        if not 0 <= msg.seq < len(items):
            self._ack(link, msg, m.MAV_MISSION_INVALID_SEQUENCE)
            return
        it = self._home_item() if msg.seq == 0 else items[msg.seq]
        current = 1 if msg.seq == self.vehicle.mission_current else 0
        args = (msg.get_srcSystem(), msg.get_srcComponent(), it.seq, it.frame, it.command, current,
                it.autocontinue, it.param1, it.param2, it.param3, it.param4)
        if msg.get_type() == "MISSION_REQUEST_INT":
            link.send(m.MAVLink_mission_item_int_message(*args, int(round(it.lat_deg * 1e7)),
                                                         int(round(it.lon_deg * 1e7)), it.alt_m, 0))
        else:
            frame = {mi.FRAME_GLOBAL_INT: mi.FRAME_GLOBAL,
                     mi.FRAME_GLOBAL_RELATIVE_ALT_INT: mi.FRAME_GLOBAL_RELATIVE_ALT}.get(it.frame, it.frame)
            args = args[:3] + (frame,) + args[4:]
            link.send(m.MAVLink_mission_item_message(*args, it.lat_deg, it.lon_deg, it.alt_m, 0))

    # -- clear and current -------------------------------------------------------------------
    def _on_clear(self, link, msg) -> None:
        if self._mtype(msg) != 0:
            self._ack(link, msg, m.MAV_MISSION_ACCEPTED, self._mtype(msg))
            return
        self._clear(link, msg)

    def _clear(self, link, msg) -> None:
        v = self.vehicle
        if self.upload is not None:
            self._ack(link, msg, m.MAV_MISSION_DENIED)
            return
        if v.in_auto() and v.armed and v.auto.started and not v.auto.done:
            self.statustext(m.MAV_SEVERITY_WARNING, "Mission clear refused: AUTO is flying it", link)
            self._ack(link, msg, m.MAV_MISSION_DENIED)
            return
        v.set_mission([self._home_item()])
        self._ack(link, msg, m.MAV_MISSION_ACCEPTED)

    def _on_set_current(self, link, msg) -> None:
        res, text = self.vehicle.set_current_item(msg.seq)
        if text:
            self.statustext(m.MAV_SEVERITY_WARNING, text, link)

    # -- progress ----------------------------------------------------------------------------
    def on_vehicle_event(self, ev) -> None:
        if ev.kind == "mission_reached":
            self.server.broadcast(m.MAVLink_mission_item_reached_message(ev.seq))
        elif ev.kind == "mission_current":
            for s in self.server.services:
                if hasattr(s, "builders") and "MISSION_CURRENT" in s.builders:
                    msg = s.builders["MISSION_CURRENT"]()
                    if msg is not None:
                        self.server.broadcast(msg)
                    break

    def tick(self, now_us: int) -> None:
        up = self.upload
        if up is None:
            return
        w = self.server.wall_s
        if w - up.progress_wall_s > TIMEOUT_WALL_S:
            self.upload = None
            up.link.send(m.MAVLink_mission_ack_message(up.sysid, up.compid, m.MAV_MISSION_OPERATION_CANCELLED, 0))
            self.statustext(m.MAV_SEVERITY_WARNING, "Mission upload timed out", up.link)
        elif w - up.last_wall_s > RETRY_WALL_S:
            self._request_next()
