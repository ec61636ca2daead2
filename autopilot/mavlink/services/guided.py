"""GUIDED targets (SET_POSITION_TARGET_LOCAL_NED / _GLOBAL_INT) and pilot input
(RC_CHANNELS_OVERRIDE, MANUAL_CONTROL). These messages have no ACK; refusals are STATUSTEXTs
rate-limited to one a second."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.frames import geodetic_to_ne
from autopilot.mavlink.services import Service

m = mavlink2
IGNORE_POS = (
    mavlink2.POSITION_TARGET_TYPEMASK_X_IGNORE
    | mavlink2.POSITION_TARGET_TYPEMASK_Y_IGNORE
    | mavlink2.POSITION_TARGET_TYPEMASK_Z_IGNORE
)
IGNORE_VEL = (
    mavlink2.POSITION_TARGET_TYPEMASK_VX_IGNORE
    | mavlink2.POSITION_TARGET_TYPEMASK_VY_IGNORE
    | mavlink2.POSITION_TARGET_TYPEMASK_VZ_IGNORE
)
IGNORE_YAW = mavlink2.POSITION_TARGET_TYPEMASK_YAW_IGNORE
UINT16_MAX = 65535
MAX_TARGET_RANGE_M = 50_000.0  # as DO_REPOSITION and DO_SET_HOME


class GuidedService(Service):
    """Position/velocity targets (SET_POSITION_TARGET_*) and pilot input (RC override, MANUAL_CONTROL)."""

    def __init__(self, server, vehicle) -> None:
        super().__init__(server, vehicle)
        self._last_refusal_us = -(10**12)

    def handlers(self) -> dict:
        return {
            "SET_POSITION_TARGET_LOCAL_NED": self._on_local,
            "SET_POSITION_TARGET_GLOBAL_INT": self._on_global,
            "RC_CHANNELS_OVERRIDE": self._on_rc_override,
            "MANUAL_CONTROL": self._on_manual,
        }

    def _refuse(self, link, text: str | None) -> None:
        if text and self.server.now_us - self._last_refusal_us >= 1_000_000:
            self._last_refusal_us = self.server.now_us
            self.statustext(m.MAV_SEVERITY_WARNING, text, link)

    def _apply(self, link, mask: int, pos, vel, yaw: float) -> None:
        v = self.vehicle
        yaw_t = None if mask & IGNORE_YAW else yaw
        if not mask & IGNORE_POS:
            o = v.est.pos_ned_m  # non-finite targets: the vehicle refuses them with its reason
            if all(math.isfinite(x) for x in pos) and math.hypot(pos[0] - o[0], pos[1] - o[1]) > MAX_TARGET_RANGE_M:
                self._refuse(link, f"Guided target: beyond {MAX_TARGET_RANGE_M / 1000:g} km")
                return
            # velocity components sent with a position are its feed-forward (bits 8/16/32 ignore)
            ff = (
                None
                if mask & IGNORE_VEL == IGNORE_VEL
                else tuple(0.0 if mask & bit else vel[i] for i, bit in enumerate((8, 16, 32)))
            )
            res, text = v.guided_position(*pos, yaw=yaw_t, vel_ff_ned=ff)
        elif not mask & IGNORE_VEL:
            res, text = v.guided_velocity_ned(*vel)
            if res == 0 and yaw_t is not None and math.isfinite(yaw_t):
                v.yaw_t = yaw_t
        else:
            res, text = 4, "Guided target: type_mask ignores position and velocity"
        if res != 0:
            self._refuse(link, text)

    def _on_local(self, link, msg) -> None:
        v = self.vehicle
        pos = [msg.x, msg.y, msg.z]
        vel = [msg.vx, msg.vy, msg.vz]
        f = msg.coordinate_frame
        p = v.est.pos_ned_m
        yaw = v.est.euler_rad[2]
        if f in (m.MAV_FRAME_BODY_NED, m.MAV_FRAME_BODY_OFFSET_NED):
            c, s = math.cos(yaw), math.sin(yaw)
            pos = [pos[0] * c - pos[1] * s, pos[0] * s + pos[1] * c, pos[2]]
            vel = [vel[0] * c - vel[1] * s, vel[0] * s + vel[1] * c, vel[2]]
        if f in (m.MAV_FRAME_LOCAL_OFFSET_NED, m.MAV_FRAME_BODY_NED, m.MAV_FRAME_BODY_OFFSET_NED):
            pos = [pos[0] + p[0], pos[1] + p[1], pos[2] + p[2]]
        elif f != m.MAV_FRAME_LOCAL_NED:
            self._refuse(link, f"Guided target: frame {f} not supported")
            return
        self._apply(link, msg.type_mask, pos, vel, msg.yaw)

    def _on_global(self, link, msg) -> None:
        v = self.vehicle
        o = v.est.origin
        if o is None:
            self._refuse(link, "Guided target: no position estimate")
            return
        mask = msg.type_mask
        pos = [0.0, 0.0, 0.0]
        if not mask & IGNORE_POS:
            lat, lon = msg.lat_int * 1e-7, msg.lon_int * 1e-7
            if abs(lat) > 90 or abs(lon) > 180:
                self._refuse(link, "Guided target: invalid latitude/longitude")
                return
            n, e = geodetic_to_ne(o[0], o[1], lat, lon)
            if msg.coordinate_frame in (m.MAV_FRAME_GLOBAL, m.MAV_FRAME_GLOBAL_INT):
                d = o[2] - msg.alt
            elif msg.coordinate_frame in (
                m.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                m.MAV_FRAME_GLOBAL_TERRAIN_ALT,
                m.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
            ):
                d = v.home_ned()[2] - msg.alt
            else:
                self._refuse(link, f"Guided target: frame {msg.coordinate_frame} not supported")
                return
            pos = [n, e, d]
        self._apply(link, mask, pos, [msg.vx, msg.vy, msg.vz], msg.yaw)

    def _on_rc_override(self, link, msg) -> None:
        v = self.vehicle
        raw = [msg.chan1_raw, msg.chan2_raw, msg.chan3_raw, msg.chan4_raw]
        ch = list(v.rc)
        for i, r in enumerate(raw):
            if r == UINT16_MAX:
                continue
            if r == 0:  # released back to the (absent) radio: centre, throttle low
                ch[i] = 1000 if i == 2 else 1500
            elif 800 <= r <= 2200:
                ch[i] = r
        v.set_rc(ch, self.server.now_us)

    def _on_manual(self, link, msg) -> None:
        """Axes in -1000..1000 (throttle z 0..1000) become PWM. INT16_MAX marks an axis as
        unused (common.xml) and any other value outside the range is absurd: that axis keeps
        its last value. A message with no valid axis is no pilot input at all."""
        ch = list(self.vehicle.rc)
        axes = (
            (msg.y, 0, -1000, 1000, lambda a: 1500 + a // 2),  # roll
            (msg.x, 1, -1000, 1000, lambda a: 1500 - a // 2),  # pitch: forward stick = low PWM
            (msg.z, 2, 0, 1000, lambda a: 1000 + a),  # throttle
            (msg.r, 3, -1000, 1000, lambda a: 1500 + a // 2),
        )  # yaw
        valid = False
        for value, i, lo, hi, pwm in axes:
            if lo <= value <= hi:
                ch[i], valid = pwm(value), True
        if valid:
            self.vehicle.set_rc(ch, self.server.now_us)
