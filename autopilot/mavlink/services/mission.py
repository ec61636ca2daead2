"""Mission microservice: upload (MISSION_COUNT -> MISSION_REQUEST per item, as ArduPilot
asks, answered by MISSION_ITEM_INT or MISSION_ITEM -> MISSION_ACK), download (any requested
seq, random access, answering both MISSION_REQUEST_INT and MISSION_REQUEST), clear, set
current, and the progress messages MISSION_CURRENT and MISSION_ITEM_REACHED. Item 0 is home.

The upload follows ArduPilot's MissionItemProtocol, timed in simulated time so that a flight's
telemetry does not depend on the speedup:

- the expected item is asked for again after RETRY_S without it; the upload is cancelled
  (MISSION_ACK MAV_MISSION_OPERATION_CANCELLED) after TIMEOUT_S without any item;
- a duplicate of an item already received is ignored; an item from the future is answered by
  asking for the expected one at once;
- the store changes only when the last item arrives and every item was valid: a refused,
  cancelled or abandoned upload leaves the previous contents intact;
- a new MISSION_COUNT from the uploading GCS restarts the transfer, MISSION_CLEAR_ALL or a
  non-ACCEPTED MISSION_ACK from it ends the transfer at once; another GCS is refused
  (MAV_MISSION_DENIED) while a transfer is open;
- the final ACCEPTED ack can be lost: the last item sent again by the same GCS after the
  commit is answered with the ACCEPTED ack again (QGroundControl and MAVSDK resend it).

Each mission type (0 mission; 1 fence and 2 rally can be added) is a `MissionStore`; the
upload state machine is the same for all of them."""

from __future__ import annotations

from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot.mavlink.services import NEVER, Service
from autopilot.mavlink.services.fence_rally import stores_for

m = mavlink2
RETRY_S = 1.0  # MissionItemProtocol: re-request after 1000 ms without the item
TIMEOUT_S = 8.0  # MissionItemProtocol: upload_timeout_ms = 8000
MAX_ITEMS = 700


class MissionStore:
    """What one mission type stores. Subclass for fence and rally; `validate` raises
    mission.MissionItemError, `clear` returns (MAV_MISSION_RESULT, text or None)."""

    mission_type = m.MAV_MISSION_TYPE_MISSION
    max_items = MAX_ITEMS

    def items(self) -> list[mi.MissionItem]:
        raise NotImplementedError

    def current(self) -> int:
        return -1

    def validate(self, item: mi.MissionItem) -> None:
        mi.validate_item(item)

    def commit(self, items: list[mi.MissionItem]) -> str:
        """Store a complete, validated upload; returns the STATUSTEXT to report it."""
        raise NotImplementedError

    def clear(self) -> tuple[int, str | None]:
        raise NotImplementedError


class VehicleMission(MissionStore):
    """Mission type 0: the vehicle's flight plan; item 0 is always the current home."""

    def __init__(self, vehicle) -> None:
        self.vehicle = vehicle

    def home_item(self) -> mi.MissionItem:
        h = self.vehicle.home or (0.0, 0.0, 0.0)
        return mi.MissionItem(0, mi.NAV_WAYPOINT, mi.FRAME_GLOBAL_INT, lat_deg=h[0], lon_deg=h[1], alt_m=h[2])

    def items(self) -> list[mi.MissionItem]:
        items = list(self.vehicle.mission_items) or [self.home_item()]
        items[0] = self.home_item()
        return items

    def current(self) -> int:
        return self.vehicle.mission_current

    def validate(self, item: mi.MissionItem) -> None:
        if item.seq == 0:  # item 0 is replaced by home
            return
        cs = getattr(self.vehicle, "COMMANDS", None)  # the vehicle's command set (mission_commands)
        if cs is not None and (item.command not in cs.supported or item.command not in mi.SUPPORTED_COMMANDS):
            cs.validate(item)  # a named refusal, or a command the shared engine runs
            if item.command not in mi.SUPPORTED_COMMANDS and cs is not mc.COPTER:
                extra = getattr(self.vehicle, "check_extra_item", None)  # the model's own limits
                if extra is not None:
                    extra(item)
                return
        self.vehicle.validate_item(item)

    def commit(self, items: list[mi.MissionItem]) -> str:
        items = list(items)
        items[0] = self.home_item()
        self.vehicle.set_mission(items)
        return f"Flight plan received: {len(items) - 1} items"

    def clear(self) -> tuple[int, str | None]:
        v = self.vehicle
        if v.in_auto() and v.armed and v.auto.started and not v.auto.done:
            return m.MAV_MISSION_DENIED, "Mission clear refused: AUTO is flying it"
        v.set_mission([self.home_item()])
        return m.MAV_MISSION_ACCEPTED, None


@dataclass
class Upload:
    """One open transfer (ArduPilot's `receiving` state) from one GCS (sysid, compid)."""

    link: object
    sysid: int
    compid: int
    mission_type: int
    count: int
    items: list = field(default_factory=list)
    last_request_us: int = 0  # last MISSION_REQUEST sent
    last_receive_us: int = 0  # last item received (or the count)
    requests: int = 0  # MISSION_REQUESTs sent, re-requests included


@dataclass(frozen=True)
class Committed:
    """The last upload that completed, to answer a resent last item (lost final ack)."""

    sysid: int
    compid: int
    count: int


class MissionService(Service):
    def __init__(self, server, vehicle) -> None:
        super().__init__(server, vehicle)
        self.stores: dict[int, MissionStore] = {}
        self.uploads: dict[int, Upload] = {}
        self.committed: dict[int, Committed] = {}
        self.add_store(VehicleMission(vehicle))  # then the fence and rally stores, if any
        for store in stores_for(vehicle):
            self.add_store(store)

    def add_store(self, store: MissionStore) -> None:
        """Serve `store.mission_type` (0 mission, 1 fence, 2 rally) with the same protocol."""
        self.stores[store.mission_type] = store

    @property
    def upload(self) -> Upload | None:
        """The open mission (type 0) upload, if any."""
        return self.uploads.get(m.MAV_MISSION_TYPE_MISSION)

    def handlers(self) -> dict:
        return {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_ITEM": self._on_item,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST": self._on_request,
            "MISSION_CLEAR_ALL": self._on_clear,
            "MISSION_SET_CURRENT": self._on_set_current,
            "MISSION_ACK": self._on_ack,
        }

    def _ack(self, link, msg, result: int, mission_type: int = 0) -> None:
        link.send(m.MAVLink_mission_ack_message(msg.get_srcSystem(), msg.get_srcComponent(), result, mission_type))

    @staticmethod
    def _mtype(msg) -> int:
        return getattr(msg, "mission_type", 0) or 0

    def _served(self, link, msg):
        """(mission type, its store); MISSION_ACK UNSUPPORTED and no store for a type not served."""
        mt = self._mtype(msg)
        store = self.stores.get(mt)
        if store is None:
            self._ack(link, msg, m.MAV_MISSION_UNSUPPORTED, mt)
        return mt, store

    @staticmethod
    def _same_gcs(up, msg) -> bool:
        return (up.sysid, up.compid) == (msg.get_srcSystem(), msg.get_srcComponent())

    # -- upload ------------------------------------------------------------------------------
    def _on_count(self, link, msg) -> None:
        mt, store = self._served(link, msg)
        if store is None:
            return
        up = self.uploads.get(mt)
        if up is not None and not self._same_gcs(up, msg):
            self._ack(link, msg, m.MAV_MISSION_DENIED, mt)
            self.statustext(m.MAV_SEVERITY_WARNING, "Mission upload in progress from another GCS", link)
            return
        self.uploads.pop(mt, None)  # the same GCS starting again restarts it
        if msg.count > store.max_items:
            self._ack(link, msg, m.MAV_MISSION_NO_SPACE, mt)
            return
        if msg.count == 0:
            self._clear(link, msg, store)
            return
        now = self.server.now_us
        self.committed.pop(mt, None)
        self.uploads[mt] = Upload(link, msg.get_srcSystem(), msg.get_srcComponent(), mt, msg.count, last_receive_us=now)
        self.wake_us = 0
        self._request_next(self.uploads[mt])

    def _request_next(self, up: Upload) -> None:
        up.last_request_us = self.server.now_us
        up.requests += 1
        up.link.send(m.MAVLink_mission_request_message(up.sysid, up.compid, len(up.items), up.mission_type))

    def _on_item(self, link, msg) -> None:
        mt = self._mtype(msg)
        up = self.uploads.get(mt)
        if up is None or not self._same_gcs(up, msg):
            done = self.committed.get(mt)
            if (
                up is None
                and done is not None
                and (done.sysid, done.compid) == (msg.get_srcSystem(), msg.get_srcComponent())
                and msg.seq == done.count - 1
            ):
                self._ack(link, msg, m.MAV_MISSION_ACCEPTED, mt)  # our final ack was lost
            return  # stray item: nothing is being uploaded
        if msg.seq < len(up.items):
            return  # a duplicate of an item already stored
        if msg.seq > len(up.items):
            self._request_next(up)  # from the future: ask for the expected one
            return
        item = self._to_item(msg)
        store = self.stores[mt]
        try:
            store.validate(item)
        except mi.MissionItemError as exc:
            del self.uploads[mt]
            self.statustext(m.MAV_SEVERITY_WARNING, f"Mission rejected: {self._named(exc, item.command)}", link)
            self._ack(link, msg, exc.result, mt)
            return
        up.items.append(item)
        up.last_receive_us = self.server.now_us
        if len(up.items) < up.count:
            self._request_next(up)
            return
        del self.uploads[mt]
        try:
            text = store.commit(up.items)
        except mi.MissionItemError as exc:  # the items are fine alone, not together
            self.statustext(m.MAV_SEVERITY_WARNING, f"Mission rejected: {exc}", link)
            self._ack(link, msg, exc.result, mt)
            return
        self.committed[mt] = Committed(up.sysid, up.compid, up.count)
        self._ack(link, msg, m.MAV_MISSION_ACCEPTED, mt)
        self.statustext(m.MAV_SEVERITY_INFO, text, link)

    def _on_ack(self, link, msg) -> None:
        """A GCS ends its own upload with a non-ACCEPTED MISSION_ACK (e.g. it gave up)."""
        mt = self._mtype(msg)
        up = self.uploads.get(mt)
        if up is not None and self._same_gcs(up, msg) and msg.type != m.MAV_MISSION_ACCEPTED:
            del self.uploads[mt]

    @staticmethod
    def _named(exc: Exception, command: int) -> str:
        """The refusal text, with pymavlink's name for a command the vehicle core does not know."""
        text = str(exc)
        entry = m.enums["MAV_CMD"].get(command)
        plain = f"command {command}"
        if plain in text and entry is not None and not entry.name.endswith("ENUM_END"):
            text = text.replace(plain, f"{entry.name} ({command})")
        return text

    @staticmethod
    def _to_item(msg) -> mi.MissionItem:
        if msg.get_type() == "MISSION_ITEM_INT":
            lat, lon = msg.x * 1e-7, msg.y * 1e-7
        else:
            lat, lon = float(msg.x), float(msg.y)
        frame = {
            mi.FRAME_GLOBAL: mi.FRAME_GLOBAL_INT,
            mi.FRAME_GLOBAL_RELATIVE_ALT: mi.FRAME_GLOBAL_RELATIVE_ALT_INT,
        }.get(msg.frame, msg.frame)
        return mi.normalise_item(
            mi.MissionItem(
                msg.seq,
                msg.command,
                frame,
                msg.param1,
                msg.param2,
                msg.param3,
                msg.param4,
                lat,
                lon,
                float(msg.z),
                msg.current,
                msg.autocontinue,
            )
        )

    # -- download ----------------------------------------------------------------------------
    def _on_request_list(self, link, msg) -> None:
        mt = self._mtype(msg)
        store = self.stores.get(mt)
        n = 0 if store is None else len(store.items())
        link.send(m.MAVLink_mission_count_message(msg.get_srcSystem(), msg.get_srcComponent(), n, mt))

    def _on_request(self, link, msg) -> None:
        mt, store = self._served(link, msg)
        if store is None:
            return
        items = store.items()
        if not 0 <= msg.seq < len(items):
            self._ack(link, msg, m.MAV_MISSION_INVALID_SEQUENCE, mt)
            return
        it = items[msg.seq]
        current = 1 if msg.seq == store.current() else 0
        args = (
            msg.get_srcSystem(),
            msg.get_srcComponent(),
            it.seq,
            it.frame,
            it.command,
            current,
            it.autocontinue,
            it.param1,
            it.param2,
            it.param3,
            it.param4,
        )
        if msg.get_type() == "MISSION_REQUEST_INT":
            link.send(
                m.MAVLink_mission_item_int_message(
                    *args, int(round(it.lat_deg * 1e7)), int(round(it.lon_deg * 1e7)), it.alt_m, mt
                )
            )
        else:
            frame = {
                mi.FRAME_GLOBAL_INT: mi.FRAME_GLOBAL,
                mi.FRAME_GLOBAL_RELATIVE_ALT_INT: mi.FRAME_GLOBAL_RELATIVE_ALT,
            }.get(it.frame, it.frame)
            args = args[:3] + (frame,) + args[4:]
            link.send(m.MAVLink_mission_item_message(*args, it.lat_deg, it.lon_deg, it.alt_m, mt))

    # -- clear and current -------------------------------------------------------------------
    def _on_clear(self, link, msg) -> None:
        mt = self._mtype(msg)
        store = self.stores.get(mt)
        if store is None:
            self._ack(link, msg, m.MAV_MISSION_ACCEPTED, mt)  # nothing stored: already clear
            return
        up = self.uploads.get(mt)
        if up is not None:
            if not self._same_gcs(up, msg):
                self._ack(link, msg, m.MAV_MISSION_DENIED, mt)
                return
            del self.uploads[mt]  # the uploading GCS ends its transfer
        self._clear(link, msg, store)

    def _clear(self, link, msg, store: MissionStore) -> None:
        result, text = store.clear()
        if text:
            self.statustext(m.MAV_SEVERITY_WARNING, text, link)
        self.committed.pop(store.mission_type, None)
        self._ack(link, msg, result, store.mission_type)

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
        if not self.uploads:
            self.wake_us = NEVER  # until an upload starts
            return
        for mt, up in list(self.uploads.items()):
            if now_us - up.last_receive_us > TIMEOUT_S * 1e6:
                del self.uploads[mt]
                up.link.send(m.MAVLink_mission_ack_message(up.sysid, up.compid, m.MAV_MISSION_OPERATION_CANCELLED, mt))
                self.statustext(m.MAV_SEVERITY_WARNING, "Mission upload timed out", up.link)
            elif now_us - up.last_request_us > RETRY_S * 1e6:
                self._request_next(up)
