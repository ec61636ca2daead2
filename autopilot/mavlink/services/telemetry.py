"""Telemetry streams: ArduPilot's stream groups with per-link rates (REQUEST_DATA_STREAM),
per-message intervals (MAV_CMD_SET_MESSAGE_INTERVAL) and one-shot REQUEST_MESSAGE."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.services import NEVER, Service
from autopilot.params import ParamSpec

m = mavlink2

# group -> (stream id, default rate Hz, messages); ArduPilot's GCS_Mavlink grouping
GROUPS = {
    "RAW_SENS": (m.MAV_DATA_STREAM_RAW_SENSORS, 2, ("RAW_IMU", "SCALED_PRESSURE")),
    "EXT_STAT": (
        m.MAV_DATA_STREAM_EXTENDED_STATUS,
        2,
        ("SYS_STATUS", "MISSION_CURRENT", "GPS_RAW_INT", "NAV_CONTROLLER_OUTPUT", "EXTENDED_SYS_STATE", "FENCE_STATUS"),
    ),
    "RC_CHAN": (m.MAV_DATA_STREAM_RC_CHANNELS, 2, ("SERVO_OUTPUT_RAW", "RC_CHANNELS")),
    "POSITION": (m.MAV_DATA_STREAM_POSITION, 4, ("GLOBAL_POSITION_INT", "LOCAL_POSITION_NED")),
    "EXTRA1": (m.MAV_DATA_STREAM_EXTRA1, 10, ("ATTITUDE",)),
    "EXTRA2": (m.MAV_DATA_STREAM_EXTRA2, 4, ("VFR_HUD",)),
    "EXTRA3": (m.MAV_DATA_STREAM_EXTRA3, 1, ("BATTERY_STATUS", "SYSTEM_TIME", "HOME_POSITION", "NAMED_VALUE_INT")),
}

STREAM_PARAMS = [
    ParamSpec(f"SR0_{g}", rate, 0, 50, "Hz", f"default {g} stream rate") for g, (_sid, rate, _msgs) in GROUPS.items()
]

MAX_RATE_HZ = 50.0


def msg_id(name: str) -> int:
    return getattr(m, f"MAVLINK_MSG_ID_{name}")


class TelemetryService(Service):
    def __init__(self, server, vehicle, builders: dict) -> None:
        super().__init__(server, vehicle)
        self.builders = builders
        self.by_id = {msg_id(n): n for n in builders}

    def on_vehicle_event(self, ev) -> None:
        """A "send_message" event (e.g. FENCE_STATUS on a fresh fence breach) goes out at once."""
        if ev.kind == "send_message" and ev.text in self.builders:
            msg = self.builders[ev.text]()
            if msg is not None:
                self.server.broadcast(msg)

    # -- per-link schedule -------------------------------------------------------------------
    def _schedule(self, link) -> dict:
        sch = link.state.get("streams")
        if sch is None:
            params = self.vehicle.params
            sch = {
                "group_hz": {g: float(params[f"SR0_{g}"]) for g in GROUPS},
                "interval_us": {},
                "next_us": {},  # per message, kept over a rate change (the plan holds it meanwhile)
                "plan": None,
                "wake_us": 0,  # the earliest due time in the plan (0: look at every stream)
            }
            link.state["streams"] = sch
        return sch

    def _interval_us(self, sch, name: str) -> int | None:
        iv = sch["interval_us"].get(name)
        if iv is not None:
            return iv if iv > 0 else None
        for g, (_sid, _rate, msgs) in GROUPS.items():
            if name in msgs:
                hz = sch["group_hz"][g]
                return int(1e6 / hz) if hz > 0 else None
        return None

    def set_group_rate(self, link, stream_id: int, hz: float, start: bool) -> None:
        sch = self._schedule(link)
        hz = min(max(hz, 0.0), MAX_RATE_HZ) if start else 0.0
        _replan(sch)
        self.wake_us = 0
        for g, (sid, _rate, _msgs) in GROUPS.items():
            if stream_id in (m.MAV_DATA_STREAM_ALL, sid):
                sch["group_hz"][g] = hz
                for name in GROUPS[g][2]:
                    sch["interval_us"].pop(name, None)

    def set_message_interval(self, link, message_id: int, interval_us: float) -> tuple[int, str | None]:
        """MAV_CMD_SET_MESSAGE_INTERVAL: -1 off, 0 back to default, else microseconds."""
        name = self.by_id.get(int(message_id)) if math.isfinite(message_id) else None
        if name is None:
            return m.MAV_RESULT_UNSUPPORTED, f"Message {message_id} not streamed"
        if not math.isfinite(interval_us) or interval_us < -1:
            return m.MAV_RESULT_DENIED, "Interval must be -1, 0 or positive"
        sch = self._schedule(link)
        _replan(sch)
        self.wake_us = 0
        if interval_us == 0:
            sch["interval_us"].pop(name, None)
        elif interval_us < 0:
            sch["interval_us"][name] = -1
        else:
            sch["interval_us"][name] = max(int(interval_us), int(1e6 / MAX_RATE_HZ))
        return m.MAV_RESULT_ACCEPTED, None

    def get_message_interval(self, link, message_id: int) -> int:
        name = self.by_id.get(int(message_id))
        if name is None:
            return 0
        iv = self._interval_us(self._schedule(link), name)
        return iv if iv is not None else -1

    def send_now(self, link, message_id: int) -> bool:
        name = self.by_id.get(int(message_id))
        if name is None:
            return False
        msg = self.builders[name]()
        if msg is None:
            return False
        link.send(msg)
        return True

    def handlers(self) -> dict:
        return {"REQUEST_DATA_STREAM": self._on_request_data_stream}

    def _on_request_data_stream(self, link, msg) -> None:
        self.set_group_rate(link, msg.req_stream_id, float(msg.req_message_rate), bool(msg.start_stop))

    def _plan(self, sch) -> list:
        """The messages this link streams as cohorts [due us, interval us, members]: messages
        with the same interval and due time (0: not sent yet), which stay in step, members
        (builder index, name, builder) in builder order; kept until a rate changes."""
        plan = sch.get("plan")
        if plan is None:
            cohorts: dict[tuple[int, int], list] = {}
            for index, (name, build) in enumerate(self.builders.items()):
                iv = self._interval_us(sch, name)
                if iv is not None:
                    cohorts.setdefault((sch["next_us"].get(name, 0), iv), []).append((index, name, build))
            plan = sch["plan"] = [[due, iv, members] for (due, iv), members in cohorts.items()]
        return plan

    def tick(self, now_us: int) -> None:
        """Send what is due on each link, in builder order; a link with nothing due before its
        `wake_us` costs one comparison (and the service is not ticked before the earliest)."""
        first = NEVER
        for link in self.server.links:
            sch = link.state.get("streams") or self._schedule(link)
            if now_us < sch["wake_us"]:
                first = min(first, sch["wake_us"])
                continue
            wake, due_now = NEVER, None
            for cohort in sch["plan"] or self._plan(sch):
                due = cohort[0]
                if now_us >= due:
                    # keep the phase without bursting after a rate change
                    iv = cohort[1]
                    due = cohort[0] = max(due + iv, now_us) if due else now_us + iv
                    due_now = cohort[2] if due_now is None else sorted(due_now + cohort[2])
                if due < wake:
                    wake = due
            sch["wake_us"] = wake  # NEVER when nothing is streamed: until a rate changes
            first = min(first, wake)
            for _index, _name, build in due_now or ():
                msg = build()
                if msg is not None:
                    link.send(msg)
        self.wake_us = first


def _replan(sch: dict) -> None:
    """Before a rate change: the plan's due times back into `next_us`, the plan to be made again."""
    for due, _iv, members in sch["plan"] or ():
        for _index, name, _build in members:
            sch["next_us"][name] = due
    sch["plan"], sch["wake_us"] = None, 0
