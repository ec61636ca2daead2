"""Who may steer: with `SYSID_ENFORCE` 1, only the ground station `SYSID_MYGCS` (default
255, as ArduPilot) may send commands, mode changes, parameter writes, mission writes, guided
targets, pilot input and signing setup. Everyone else can still read: heartbeats, streams,
parameter and mission downloads, message-interval requests. (ArduPilot's old SYSID_ENFORCE
and today's MAV_OPTIONS bit 0 drop every message from other systems; here reads stay open so
a second tool can watch.) A refused write is answered as its protocol refuses: COMMAND_ACK
DENIED, PARAM_VALUE with the unchanged value, MISSION_ACK DENIED, plus a STATUSTEXT at most
once every 5 simulated seconds."""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

m = mavlink2
WRITE_MESSAGES = frozenset(
    {
        "COMMAND_LONG",
        "COMMAND_INT",
        "SET_MODE",
        "PARAM_SET",
        "MISSION_COUNT",
        "MISSION_ITEM",
        "MISSION_ITEM_INT",
        "MISSION_CLEAR_ALL",
        "MISSION_SET_CURRENT",
        "MISSION_WRITE_PARTIAL_LIST",
        "SET_POSITION_TARGET_LOCAL_NED",
        "SET_POSITION_TARGET_GLOBAL_INT",
        "SET_ATTITUDE_TARGET",
        "RC_CHANNELS_OVERRIDE",
        "MANUAL_CONTROL",
        "SETUP_SIGNING",
        "SET_HOME_POSITION",
        "SET_GPS_GLOBAL_ORIGIN",
        "FILE_TRANSFER_PROTOCOL",
        "CAN_FRAME",
        "CANFD_FRAME",
        "CAN_FILTER_MODIFY",
    }
)
# commands that only ask for telemetry: open to every system
READ_COMMANDS = frozenset(
    {
        m.MAV_CMD_SET_MESSAGE_INTERVAL,
        m.MAV_CMD_GET_MESSAGE_INTERVAL,
        m.MAV_CMD_REQUEST_MESSAGE,
        m.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
        m.MAV_CMD_REQUEST_PROTOCOL_VERSION,
    }
)
REPORT_EVERY_US = 5_000_000


class WriteGate:
    """`gate(link, msg)` is True when the router may dispatch `msg`."""

    def __init__(self, server, params) -> None:
        self.server = server
        self.params = params
        self.refused = 0
        self._last_report_us = -REPORT_EVERY_US

    def is_write(self, msg) -> bool:
        name = msg.get_type()
        if name in ("COMMAND_LONG", "COMMAND_INT"):
            return msg.command not in READ_COMMANDS
        return name in WRITE_MESSAGES

    def __call__(self, link, msg) -> bool:
        if not self.params.get("SYSID_ENFORCE", 0) or not self.is_write(msg):
            return True
        gcs = int(self.params["SYSID_MYGCS"])
        if msg.get_srcSystem() == gcs:
            return True
        self.refused += 1
        self._refuse(link, msg, gcs)
        return False

    def _refuse(self, link, msg, gcs: int) -> None:
        name, sysid, compid = msg.get_type(), msg.get_srcSystem(), msg.get_srcComponent()
        if name in ("COMMAND_LONG", "COMMAND_INT", "SET_MODE"):
            cmd = m.MAV_CMD_DO_SET_MODE if name == "SET_MODE" else msg.command
            link.send(m.MAVLink_command_ack_message(cmd, m.MAV_RESULT_DENIED, 0, 0, sysid, compid))
        elif name == "PARAM_SET":
            svc = next((s for s in self.server.services if hasattr(s, "value_msg")), None)
            pid = msg.param_id.decode("ascii", "replace") if isinstance(msg.param_id, bytes) else msg.param_id
            pid = pid.split("\x00", 1)[0].strip()
            if svc is not None and pid in self.params:
                link.send(svc.value_msg(pid))
        elif name.startswith("MISSION_") and name != "MISSION_SET_CURRENT":
            link.send(
                m.MAVLink_mission_ack_message(sysid, compid, m.MAV_MISSION_DENIED, getattr(msg, "mission_type", 0) or 0)
            )
        now = self.server.now_us
        if now - self._last_report_us >= REPORT_EVERY_US:
            self._last_report_us = now
            text = f"{name} from {sysid} refused: SYSID_MYGCS {gcs}"[:50]
            link.send(m.MAVLink_statustext_message(m.MAV_SEVERITY_WARNING, text.encode()))
