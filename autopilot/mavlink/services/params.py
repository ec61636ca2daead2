"""Parameter microservice: PARAM_REQUEST_LIST (paced), PARAM_REQUEST_READ by name or index,
PARAM_SET answered with PARAM_VALUE carrying the stored value (the old one on refusal)."""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.framing import light
from autopilot.mavlink.services import NEVER, Service
from autopilot.params import ParamError, ParamStore

m = mavlink2
PARAMS_PER_TICK = 20
PARAM_VALUE = light(m.MAVLink_param_value_message)


def _name(raw) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return raw.split("\x00", 1)[0].strip()


class ParamService(Service):
    def __init__(self, server, vehicle, store: ParamStore) -> None:
        super().__init__(server, vehicle)
        self.store = store

    def handlers(self) -> dict:
        return {"PARAM_REQUEST_LIST": self._on_list, "PARAM_REQUEST_READ": self._on_read, "PARAM_SET": self._on_set}

    def value_msg(self, name: str):
        """PARAM_VALUE of `name` (a framing.light message: sent as pymavlink's bytes)."""
        spec = self.store.spec(name)
        ptype = m.MAV_PARAM_TYPE_INT32 if spec.integer else m.MAV_PARAM_TYPE_REAL32
        return PARAM_VALUE(name.encode(), float(self.store[name]), ptype, len(self.store), self.store.index(name))

    def _on_list(self, link, msg) -> None:
        link.state["param_queue"] = list(range(len(self.store)))
        self.wake_us = 0

    def _on_read(self, link, msg) -> None:
        try:
            name = self.store.name_at(msg.param_index) if msg.param_index >= 0 else _name(msg.param_id)
            link.send(self.value_msg(name))
        except ParamError as exc:
            self.statustext(m.MAV_SEVERITY_WARNING, str(exc), link)

    def _on_set(self, link, msg) -> None:
        name = _name(msg.param_id)
        if name not in self.store:
            self.statustext(m.MAV_SEVERITY_WARNING, f"Unknown parameter {name}"[:50], link)
            return
        try:
            self.store.set(name, msg.param_value)
        except ParamError as exc:
            self.statustext(m.MAV_SEVERITY_WARNING, f"Param refused: {exc}"[:50], link)
            link.send(self.value_msg(name))  # tells the GCS the value did not change
            return
        except OSError as exc:  # saving failed: the value is set, say so
            self.statustext(m.MAV_SEVERITY_ERROR, f"Param save failed: {exc.strerror}"[:50], link)
        self.server.broadcast(self.value_msg(name))

    def tick(self, now_us: int) -> None:
        busy = False
        for link in self.server.links:
            q = link.state.get("param_queue")
            if q:
                for idx in q[:PARAMS_PER_TICK]:
                    link.send(self.value_msg(self.store.name_at(idx)))
                del q[:PARAMS_PER_TICK]
                busy = busy or bool(q)
        if not busy:
            self.wake_us = NEVER  # until the next PARAM_REQUEST_LIST
