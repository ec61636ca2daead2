"""Command microservice: COMMAND_LONG / COMMAND_INT -> the flight stack -> COMMAND_ACK, plus
the legacy SET_MODE message (acknowledged as MAV_CMD_DO_SET_MODE, as ArduPilot does)."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.frames import geodetic_to_ne
from autopilot.mavlink.services import Service

m = mavlink2
FORCE_MAGIC = 21196
MAX_TARGET_RANGE_M = 50_000.0  # as far as DO_SET_HOME may move home


class CommandService(Service):
    def __init__(self, server, vehicle, telemetry) -> None:
        super().__init__(server, vehicle)
        self.telemetry = telemetry
        self.table = {
            m.MAV_CMD_COMPONENT_ARM_DISARM: self._arm_disarm,
            m.MAV_CMD_DO_SET_MODE: self._do_set_mode,
            m.MAV_CMD_NAV_TAKEOFF: self._takeoff,
            m.MAV_CMD_NAV_LAND: lambda link, p, is_int: self.vehicle.set_role("LAND"),
            m.MAV_CMD_NAV_RETURN_TO_LAUNCH: lambda link, p, is_int: self.vehicle.set_role("RTL"),
            m.MAV_CMD_NAV_LOITER_UNLIM: lambda link, p, is_int: self.vehicle.set_role("LOITER"),
            m.MAV_CMD_MISSION_START: lambda link, p, is_int: self.vehicle.mission_start(),
            m.MAV_CMD_DO_CHANGE_SPEED: self._change_speed,
            m.MAV_CMD_DO_SET_HOME: self._set_home,
            m.MAV_CMD_DO_SET_MISSION_CURRENT: self._set_current,
            m.MAV_CMD_DO_REPOSITION: self._reposition,
            m.MAV_CMD_CONDITION_YAW: self._condition_yaw,
            m.MAV_CMD_DO_SET_SERVO: lambda link, p, is_int: self._int_args(p, 2, self.vehicle.do_set_servo),
            m.MAV_CMD_DO_REPEAT_SERVO: lambda link, p, is_int: self._int_args(
                p, 3, lambda ch, pwm, n: self.vehicle.do_repeat_servo(ch, pwm, n, p[3]), positive=3
            ),
            m.MAV_CMD_DO_SET_RELAY: lambda link, p, is_int: self._int_args(p, 2, self.vehicle.do_set_relay),
            m.MAV_CMD_DO_REPEAT_RELAY: lambda link, p, is_int: self._int_args(
                p, 2, lambda r, n: self.vehicle.do_repeat_relay(r, n, p[2]), positive=2
            ),
            m.MAV_CMD_DO_PAUSE_CONTINUE: lambda link, p, is_int: self._int_args(
                p,
                1,
                lambda v: (
                    self.vehicle.pause_continue(v == 0)
                    if v in (0, 1)
                    else (m.MAV_RESULT_DENIED, "Pause/continue: param1 must be 0 or 1")
                ),
            ),
            m.MAV_CMD_DO_LAND_START: lambda link, p, is_int: self.vehicle.start_landing_sequence(),
            m.MAV_CMD_DO_FENCE_ENABLE: lambda link, p, is_int: self._int_args(p, 1, self.vehicle.fence_enable),
            m.MAV_CMD_SET_MESSAGE_INTERVAL: self._set_interval,
            m.MAV_CMD_GET_MESSAGE_INTERVAL: self._get_interval,
            m.MAV_CMD_REQUEST_MESSAGE: self._request_message,
            m.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: lambda link, p, is_int: self._request_message(
                link, [m.MAVLINK_MSG_ID_AUTOPILOT_VERSION] + p[1:], is_int
            ),
        }
        self._frame: int | None = None  # frame of the COMMAND_INT being handled

    def register(self, command: int, fn) -> None:
        """Let another service (e.g. the CAN bridge) handle a command id."""
        self.table[command] = fn

    def handlers(self) -> dict:
        return {"COMMAND_LONG": self._on_long, "COMMAND_INT": self._on_int, "SET_MODE": self._on_set_mode}

    # -- dispatch ----------------------------------------------------------------------------
    def _on_long(self, link, msg) -> None:
        p = [msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7]
        self._dispatch(link, msg, msg.command, p, False)

    def _on_int(self, link, msg) -> None:
        p = [msg.param1, msg.param2, msg.param3, msg.param4, msg.x * 1e-7, msg.y * 1e-7, msg.z]
        self._dispatch(link, msg, msg.command, p, True, frame=msg.frame)

    def _dispatch(self, link, msg, command: int, p: list[float], is_int: bool, frame: int | None = None) -> None:
        fn = self.table.get(command)
        if fn is None:
            result, text = m.MAV_RESULT_UNSUPPORTED, None
        else:
            self._frame = frame
            result, text = fn(link, p, is_int)
        if text:
            sev = m.MAV_SEVERITY_INFO if result == m.MAV_RESULT_ACCEPTED else m.MAV_SEVERITY_WARNING
            self.statustext(sev, text, link)
        link.send(m.MAVLink_command_ack_message(command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))

    def _on_set_mode(self, link, msg) -> None:
        if msg.target_system not in (0, self.server.sysid):
            return
        if not msg.base_mode & m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            result, text = m.MAV_RESULT_DENIED, "SET_MODE needs MAV_MODE_FLAG_CUSTOM_MODE_ENABLED"
        else:
            result, text = self.vehicle.set_mode(msg.custom_mode)
        if text:
            self.statustext(m.MAV_SEVERITY_WARNING, text, link)
        link.send(
            m.MAVLink_command_ack_message(
                m.MAV_CMD_DO_SET_MODE, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
            )
        )

    # -- commands ----------------------------------------------------------------------------
    @staticmethod
    def _finite(*vals: float) -> bool:
        return all(math.isfinite(v) for v in vals)

    def _int_args(self, p, n: int, fn, positive: int | None = None):
        """Call fn with the first n params as integers (DENIED if they are not), param[positive]
        a positive duration."""
        if not self._finite(*p[:n]) or any(v != int(v) for v in p[:n]):
            return m.MAV_RESULT_DENIED, f"Command: param1..{n} must be integers"
        if positive is not None and not (self._finite(p[positive]) and p[positive] > 0):
            return m.MAV_RESULT_DENIED, f"Command: param{positive + 1} must be a positive time"
        return fn(*(int(v) for v in p[:n]))

    def _arm_disarm(self, link, p, is_int):
        if not self._finite(p[0], p[1]) or p[0] not in (0.0, 1.0):
            return m.MAV_RESULT_DENIED, "Arm: param1 must be 0 or 1"
        force = p[1] == FORCE_MAGIC
        return self.vehicle.arm(force) if p[0] == 1.0 else self.vehicle.disarm(force)

    def _do_set_mode(self, link, p, is_int):
        if not self._finite(p[0], p[1]) or p[1] != int(p[1]):
            return m.MAV_RESULT_DENIED, "Set mode: custom mode must be an integer"
        if not int(p[0]) & m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return m.MAV_RESULT_DENIED, "Set mode: base mode needs CUSTOM_MODE_ENABLED"
        return self.vehicle.set_mode(int(p[1]))

    def _takeoff(self, link, p, is_int):
        if not self._finite(p[6]):
            return m.MAV_RESULT_DENIED, "Takeoff: altitude is not finite"
        return self.vehicle.takeoff(p[6])

    def _change_speed(self, link, p, is_int):
        if not self._finite(p[1]):
            return m.MAV_RESULT_DENIED, "Change speed: speed is not finite"
        if p[1] == -1:  # -1 = no change (common.xml)
            return m.MAV_RESULT_ACCEPTED, None
        if p[1] == -2:  # -2 = back to the default speed
            if hasattr(self.vehicle, "speed_override_mps"):
                self.vehicle.speed_override_mps = 0.0  # the copter: 0 means WPNAV_SPEED again
            elif hasattr(self.vehicle, "speed_override"):
                self.vehicle.speed_override = None  # the airships: their cruise parameter
            return m.MAV_RESULT_ACCEPTED, None
        if p[1] < 0:
            return m.MAV_RESULT_DENIED, "Change speed: speed must be >= 0, -1 (no change) or -2 (default)"
        return self.vehicle.set_speed_override(p[1])

    def _set_home(self, link, p, is_int):
        if p[0] == 1:
            return self.vehicle.set_home_current()
        return self.vehicle.set_home(p[4], p[5], p[6])

    def _set_current(self, link, p, is_int):
        if not self._finite(p[0]) or p[0] != int(p[0]):
            return m.MAV_RESULT_DENIED, "Set current: sequence must be an integer"
        return self.vehicle.set_current_item(int(p[0]))

    def _reposition(self, link, p, is_int):
        v = self.vehicle
        # check the location before switching to GUIDED: a refused reposition changes nothing
        if not self._finite(p[4], p[5], p[6]) or abs(p[4]) > 90 or abs(p[5]) > 180 or (p[4] == 0 and p[5] == 0):
            return m.MAV_RESULT_DENIED, "Reposition: invalid location"
        o = v.est.origin
        if o is None:
            return m.MAV_RESULT_FAILED, "Reposition: no position estimate"
        if math.hypot(*geodetic_to_ne(o[0], o[1], p[4], p[5])) > MAX_TARGET_RANGE_M:
            return m.MAV_RESULT_DENIED, f"Reposition: more than {MAX_TARGET_RANGE_M / 1000:g} km away"
        if v.mode.number != v.role("GUIDED"):
            res, text = v.set_role("GUIDED")
            if res != m.MAV_RESULT_ACCEPTED:
                return res, text
        n, e = geodetic_to_ne(o[0], o[1], p[4], p[5])
        frame = self._frame if is_int else m.MAV_FRAME_GLOBAL_RELATIVE_ALT
        d = (o[2] - p[6]) if frame in (m.MAV_FRAME_GLOBAL, m.MAV_FRAME_GLOBAL_INT) else v.home_ned()[2] - p[6]
        return v.guided_position(n, e, d)

    def _condition_yaw(self, link, p, is_int):
        if not self._finite(p[0], p[2], p[3]):
            return m.MAV_RESULT_DENIED, "Condition yaw: non-finite parameter"
        if not 0.0 <= p[0] <= 360.0 or p[3] not in (0.0, 1.0):  # as ArduCopter checks it
            return m.MAV_RESULT_DENIED, "Condition yaw: angle 0..360 deg, param4 0 (absolute) or 1 (relative)"
        v = self.vehicle
        yaw = math.radians(p[0])
        if p[3] == 1:
            yaw = v.est.euler_rad[2] + (yaw if p[2] >= 0 else -yaw)
        v.yaw_t = math.atan2(math.sin(yaw), math.cos(yaw))
        return m.MAV_RESULT_ACCEPTED, None

    def _set_interval(self, link, p, is_int):
        return self.telemetry.set_message_interval(link, p[0], p[1])

    def _get_interval(self, link, p, is_int):
        if not self._finite(p[0]) or p[0] != int(p[0]) or not 0 <= p[0] <= 0xFFFFFF:
            return m.MAV_RESULT_DENIED, "Get message interval: param1 must be a message id"
        iv = self.telemetry.get_message_interval(link, p[0])
        link.send(m.MAVLink_message_interval_message(int(p[0]) & 0xFFFF, iv))
        return m.MAV_RESULT_ACCEPTED, None

    def _request_message(self, link, p, is_int):
        if not self._finite(p[0]) or p[0] != int(p[0]) or not 0 <= p[0] <= 0xFFFFFF:
            return m.MAV_RESULT_DENIED, "Request message: param1 must be a message id"
        if self.telemetry.send_now(link, int(p[0])):
            return m.MAV_RESULT_ACCEPTED, None
        return m.MAV_RESULT_UNSUPPORTED, None
