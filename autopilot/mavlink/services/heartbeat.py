"""HEARTBEAT out at 1 Hz of sim time, banner STATUSTEXTs to each new GCS, GCS heartbeat
tracking and the vehicle's STATUSTEXT events.

Only HEARTBEATs whose sysid is SYSID_MYGCS feed the GCS failsafe, stamped with the simulated
time of the poll that received them (autopilot/failsafe.py): another GCS neither feeds nor
masks it, and the timeout is in simulated seconds, as in ArduPilot SITL. A GCS that sends its
heartbeats by wall clock at speedup S arrives every S simulated seconds: above speedup
FS_GCS_TIMEOUT it trips the failsafe, so send them at 1 Hz of vehicle time (gcs_tools does)."""

from __future__ import annotations

from pymavlink import mavftp_op as ftp
from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.framing import light
from autopilot.mavlink.services import Service

m = mavlink2
HEARTBEAT = light(m.MAVLink_heartbeat_message)


class HeartbeatService(Service):
    """HEARTBEAT out, banner to each new GCS, GCS-lost tracking and the vehicle's STATUSTEXTs."""

    def __init__(self, server, vehicle, mav_type: int, banner: list[str]) -> None:
        super().__init__(server, vehicle)
        self.mav_type = mav_type
        self.banner = banner
        self._next_us = 0

    def handlers(self) -> dict:
        return {"HEARTBEAT": self._on_heartbeat}

    def _on_heartbeat(self, link, msg) -> None:
        mine = msg.get_srcSystem() == self.vehicle.params["SYSID_MYGCS"]
        if mine:
            self.vehicle.failsafes.heartbeat(self.server.now_us)
        if msg.type == m.MAV_TYPE_GCS or mine:
            if not link.state.get("greeted"):
                link.state["greeted"] = True
                for line in self.banner:
                    self.statustext(m.MAV_SEVERITY_INFO, line, link)

    def heartbeat(self):
        """The vehicle's HEARTBEAT now: ArduPilot base-mode flags, custom mode, MAV_STATE (a
        framing.light message)."""
        v = self.vehicle
        base = (
            m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            | m.MAV_MODE_FLAG_STABILIZE_ENABLED
            | m.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
        )
        if v.mode.guided_flag:
            base |= m.MAV_MODE_FLAG_GUIDED_ENABLED
        if v.armed:
            base |= m.MAV_MODE_FLAG_SAFETY_ARMED
        if v.failsafe_active:
            status = m.MAV_STATE_CRITICAL
        elif v.landed:
            status = m.MAV_STATE_STANDBY
        else:
            status = m.MAV_STATE_ACTIVE
        return HEARTBEAT(self.mav_type, m.MAV_AUTOPILOT_ARDUPILOTMEGA, base, v.mode.number, status, 3)

    def tick(self, now_us: int) -> None:
        """Send the 1 Hz HEARTBEAT, update gcs_lost, and send the queued STATUSTEXT events."""
        v = self.vehicle
        if now_us >= self._next_us:
            self._next_us = now_us + 1_000_000
            self.server.broadcast(self.heartbeat())
        v.gcs_lost = v.failsafes.gcs_lost(now_us, v.params)
        while v.events:
            ev = v.events.popleft()
            if ev.kind == "statustext":
                self.statustext(ev.severity, ev.text)
            else:
                for s in self.server.services:
                    on_event = getattr(s, "on_vehicle_event", None)
                    if on_event is not None:
                        on_event(ev)


class FtpRefusalService(Service):
    """MAVFTP is not offered: every request gets a well-formed NAK at once, so MAVProxy and
    QGroundControl fall back to PARAM_REQUEST_LIST without retrying. The reply is packed by
    pymavlink's FTP_OP; the two error codes are ours because pymavlink keeps them in mavftp
    (which imports mavutil); tests/unit/test_formats.py pins them to mavftp.FtpError."""

    OPENS = {ftp.OP_ListDirectory, ftp.OP_OpenFileRO, ftp.OP_CreateFile, ftp.OP_OpenFileWO}
    NAK = ftp.OP_Nack
    FILE_NOT_FOUND, FAIL = 10, 1

    def handlers(self) -> dict:
        return {"FILE_TRANSFER_PROTOCOL": self._on_ftp}

    def _on_ftp(self, link, msg) -> None:
        p = bytes(msg.payload)
        if len(p) < 12:
            return
        seq = p[0] | (p[1] << 8)
        session, opcode = p[2], p[3]
        code = self.FILE_NOT_FOUND if opcode in self.OPENS else self.FAIL
        nak = ftp.FTP_OP((seq + 1) & 0xFFFF, session, self.NAK, 1, opcode, 0, 0, bytearray([code])).pack()
        payload = list(nak + bytes(251 - len(nak)))
        link.send(m.MAVLink_file_transfer_protocol_message(0, msg.get_srcSystem(), msg.get_srcComponent(), payload))
