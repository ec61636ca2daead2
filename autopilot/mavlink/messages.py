"""Telemetry message builders for any FlightStack: each reads the stack's estimate and
outputs (never truth) and returns a message (a framing.light stand-in of pymavlink's class,
which frames to the same bytes), or None if not ready. A vehicle whose
telemetry differs subclasses VehicleMessages and overrides the builders it needs."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.framing import light
from autopilot.stack import CTRL_ALL, mode_control_bits

m = mavlink2
INT16_MAX = 32767
UINT16_MAX = 65535

# SYS_STATUS sensor bits
SENSORS = (
    m.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | m.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | m.MAV_SYS_STATUS_SENSOR_3D_MAG
    | m.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | m.MAV_SYS_STATUS_SENSOR_GPS
    | m.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | m.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | m.MAV_SYS_STATUS_SENSOR_YAW_POSITION
    | m.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
    | m.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | m.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | m.MAV_SYS_STATUS_AHRS
    | m.MAV_SYS_STATUS_SENSOR_BATTERY
    | m.MAV_SYS_STATUS_PREARM_CHECK
)

CONTROLLERS = (
    m.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | m.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | m.MAV_SYS_STATUS_SENSOR_YAW_POSITION
    | m.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
    | m.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
)
assert CONTROLLERS == CTRL_ALL

CAPABILITIES = (
    m.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
    | m.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | m.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | m.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | m.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | m.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
    | m.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | m.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
)
FENCE_RALLY_CAPABILITIES = m.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE | m.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
FIRMWARE_VERSION = (4, 5, 0)  # the ArduCopter behaviour this emulates

# what the builders return: light stand-ins of pymavlink's classes (framing.light), built at a
# third of the cost and sent as the same bytes
ATTITUDE = light(m.MAVLink_attitude_message)
AUTOPILOT_VERSION = light(m.MAVLink_autopilot_version_message)
BATTERY_STATUS = light(m.MAVLink_battery_status_message)
EXTENDED_SYS_STATE = light(m.MAVLink_extended_sys_state_message)
FENCE_STATUS = light(m.MAVLink_fence_status_message)
GLOBAL_POSITION_INT = light(m.MAVLink_global_position_int_message)
GPS_RAW_INT = light(m.MAVLink_gps_raw_int_message)
HOME_POSITION = light(m.MAVLink_home_position_message)
LOCAL_POSITION_NED = light(m.MAVLink_local_position_ned_message)
MISSION_CURRENT = light(m.MAVLink_mission_current_message)
NAMED_VALUE_INT = light(m.MAVLink_named_value_int_message)
NAV_CONTROLLER_OUTPUT = light(m.MAVLink_nav_controller_output_message)
RAW_IMU = light(m.MAVLink_raw_imu_message)
RC_CHANNELS = light(m.MAVLink_rc_channels_message)
SCALED_PRESSURE = light(m.MAVLink_scaled_pressure_message)
SERVO_OUTPUT_RAW = light(m.MAVLink_servo_output_raw_message)
SYS_STATUS = light(m.MAVLink_sys_status_message)
SYSTEM_TIME = light(m.MAVLink_system_time_message)
VFR_HUD = light(m.MAVLink_vfr_hud_message)


def _hdg_cdeg(yaw: float) -> int:
    return int(round(math.degrees(yaw) * 100)) % 36000


class VehicleMessages:
    """Builders bound to one vehicle; `builders()` is what TelemetryService streams."""

    LAW_NUMBERS = {"pid": 0, "lqr": 1}  # stack.law -> CTRL_LAW value (CTRL_TYPE numbering)

    def __init__(self, vehicle, server, battery_capacity_mah_param: str = "BATT_CAPACITY") -> None:
        self.v = vehicle
        self.server = server
        self.cap_param = battery_capacity_mah_param

    def boot_ms(self) -> int:
        return self.server.now_us // 1000

    def builders(self) -> dict:
        return {
            "SYS_STATUS": self.sys_status,
            "GPS_RAW_INT": self.gps_raw_int,
            "MISSION_CURRENT": self.mission_current,
            "NAV_CONTROLLER_OUTPUT": self.nav_controller_output,
            "EXTENDED_SYS_STATE": self.extended_sys_state,
            "RAW_IMU": self.raw_imu,
            "SCALED_PRESSURE": self.scaled_pressure,
            "SERVO_OUTPUT_RAW": self.servo_output_raw,
            "RC_CHANNELS": self.rc_channels,
            "GLOBAL_POSITION_INT": self.global_position_int,
            "LOCAL_POSITION_NED": self.local_position_ned,
            "ATTITUDE": self.attitude,
            "VFR_HUD": self.vfr_hud,
            "BATTERY_STATUS": self.battery_status,
            "SYSTEM_TIME": self.system_time,
            "HOME_POSITION": self.home_position,
            "AUTOPILOT_VERSION": self.autopilot_version,
            "NAMED_VALUE_INT": self.control_law,
            "FENCE_STATUS": self.fence_status,
        }

    def fence_status(self):
        """FENCE_STATUS while a fence is enabled (ArduPilot's send_fence_status)."""
        g = getattr(self.v, "geofencing", None)
        if g is None or not g.fence.is_enabled():
            return None
        st = g.fence.status()
        return FENCE_STATUS(
            st.breach_status, st.breach_count, st.breach_type, st.breach_time_ms & 0xFFFFFFFF, st.breach_mitigation
        )

    def _fence_bits(self, present: int, enabled: int, health: int) -> tuple[int, int, int]:
        g = getattr(self.v, "geofencing", None)
        if g is None or not g.fence.present():
            return present, enabled, health
        bit = m.MAV_SYS_STATUS_GEOFENCE
        present |= bit
        if g.fence.is_enabled() and self.v.params["FENCE_ACTION"] != 0:
            enabled |= bit
        if not g.fence.breaches:
            health |= bit
        return present, enabled, health

    def control_law(self):
        """NAMED_VALUE_INT "CTRL_LAW": the law flying now (LAW_NUMBERS, -1 for any other)."""
        law = self.LAW_NUMBERS.get(self.v.law, -1)
        return NAMED_VALUE_INT(self.boot_ms(), b"CTRL_LAW", law)

    def _remaining_pct(self) -> int:
        cap = self.v.params[self.cap_param]
        return max(0, min(100, int(round(100.0 * (1.0 - self.v.consumed_mah / cap)))))

    def sys_status(self):
        """present: every sensor and controller; enabled: the sensors and the controllers the
        mode runs (mode_control_bits, ArduPilot's per-mode rule); health: enabled ones that are
        healthy."""
        v = self.v
        off = CONTROLLERS & ~mode_control_bits(v.mode)
        enabled = SENSORS & ~off
        health = enabled
        if v.last_gps is None or v.last_gps.fix_type < 3:
            health &= ~m.MAV_SYS_STATUS_SENSOR_GPS
        if not v.est.attitude_ok:
            health &= ~m.MAV_SYS_STATUS_AHRS
        if v.prearm_failure() is not None:
            health &= ~m.MAV_SYS_STATUS_PREARM_CHECK
        b = v.battery
        present, enabled, health = self._fence_bits(SENSORS, enabled, health)
        return SYS_STATUS(
            present,
            enabled,
            health,
            300,
            int(b.voltage_v * 1000),
            int(b.current_a * 100),
            self._remaining_pct(),
            *self.server.comm_status(),
            0,
            0,
            0,
            0,
        )

    def gps_raw_int(self):
        g = self.v.last_gps
        if g is None:
            return None
        vn, ve, _vd = g.vel_ned_mps
        spd = math.hypot(vn, ve)
        cog = int(round(math.degrees(math.atan2(ve, vn)) * 100)) % 36000 if spd > 0.1 else UINT16_MAX
        return GPS_RAW_INT(
            g.time_us,
            g.fix_type,
            g.lat_e7,
            g.lon_e7,
            g.alt_msl_mm,
            min(int(g.eph_m * 100), UINT16_MAX),
            min(int(g.epv_m * 100), UINT16_MAX),
            int(round(spd * 100)),
            cog,
            g.num_sats,
        )

    def mission_current(self):
        v = self.v
        total = max(len(v.mission_items) - 1, 0)
        if total == 0:
            state = m.MISSION_STATE_NO_MISSION
        elif v.in_auto() and v.auto.started and not v.auto.done:
            state = m.MISSION_STATE_ACTIVE
        elif v.auto.done:
            state = m.MISSION_STATE_COMPLETE
        else:
            state = m.MISSION_STATE_NOT_STARTED
        return MISSION_CURRENT(v.mission_current, total, state, 1 if v.in_auto() else 0)

    def nav_controller_output(self):
        roll, pitch, nav_bearing, target_bearing, dist, alt_err = self.v.nav_output()
        return NAV_CONTROLLER_OUTPUT(
            roll, pitch, int(nav_bearing) % 360, int(round(target_bearing)), int(min(dist, 65535)), alt_err, 0.0, 0.0
        )

    def extended_sys_state(self):
        return EXTENDED_SYS_STATE(m.MAV_VTOL_STATE_UNDEFINED, self.v.landed_state)

    def raw_imu(self):
        s, mag = self.v.last_imu, self.v.last_mag
        if s is None:
            return None
        a = [int(round(x / 9.80665 * 1000)) for x in s.accel_frd_mps2]
        g = [int(round(x * 1000)) for x in s.gyro_frd_rads]
        mg = [int(round(x * 1000)) for x in mag.field_frd_gauss] if mag else [0, 0, 0]
        return RAW_IMU(s.time_us, *a, *g, *mg, 0, 0)

    def scaled_pressure(self):
        b = self.v.last_baro
        if b is None:
            return None
        return SCALED_PRESSURE(self.boot_ms(), b.pressure_pa / 100.0, 0.0, int(round(b.temperature_c * 100)))

    def servo_output_raw(self):
        pwm = (self.v.servo_pwm() + [0] * 16)[:16]
        return SERVO_OUTPUT_RAW((self.server.now_us) & 0xFFFFFFFF, 0, *pwm)

    def rc_channels(self):
        v = self.v
        rc = list(v.rc) if v.rc_fresh() else [0, 0, 0, 0]
        chans = (rc + [0] * 18)[:18]
        return RC_CHANNELS(self.boot_ms(), 4 if v.rc_fresh() else 0, *chans, 255 if v.rc_fresh() else 0)

    def global_position_int(self):
        v = self.v
        pos = v.position_geodetic()
        if pos is None:
            return None
        e = v.est
        vn, ve, vd = e.vel_ned_mps
        return GLOBAL_POSITION_INT(
            self.boot_ms(),
            int(round(pos[0] * 1e7)),
            int(round(pos[1] * 1e7)),
            int(round(pos[2] * 1000)),
            int(round(v.alt_above_home_m() * 1000)),
            int(round(vn * 100)),
            int(round(ve * 100)),
            int(round(vd * 100)),
            _hdg_cdeg(e.euler_rad[2]),
        )

    def local_position_ned(self):
        e = self.v.est
        if e.origin is None:
            return None
        return LOCAL_POSITION_NED(self.boot_ms(), *e.pos_ned_m, *e.vel_ned_mps)

    def attitude(self):
        e = self.v.est
        return ATTITUDE(self.boot_ms(), *e.euler_rad, *e.rates_frd_rads)

    def vfr_hud(self):
        v = self.v
        e = v.est
        gs = math.hypot(e.vel_ned_mps[0], e.vel_ned_mps[1])
        pos = v.position_geodetic()
        hdg = int(math.degrees(e.euler_rad[2])) % 360
        throttle_pct = int(round(100 * min(max(v.throttle_out, 0.0), 1.0)))
        return VFR_HUD(v.airspeed_mps(), gs, hdg, throttle_pct, pos[2] if pos else 0.0, -e.vel_ned_mps[2])

    def battery_status(self):
        v = self.v
        b = v.battery
        mv = int(b.voltage_v * 1000)
        cells = [min(mv, UINT16_MAX - 1)] + [UINT16_MAX] * 9
        return BATTERY_STATUS(
            0,
            m.MAV_BATTERY_FUNCTION_ALL,
            m.MAV_BATTERY_TYPE_LIPO,
            INT16_MAX,
            cells,
            int(b.current_a * 100),
            int(v.consumed_mah),
            -1,
            self._remaining_pct(),
        )

    def system_time(self):
        return SYSTEM_TIME(0, self.boot_ms())

    def home_position(self):
        v = self.v
        if v.home is None:
            return None
        lat, lon, alt = v.home
        n, e, d = v.home_ned()
        return HOME_POSITION(
            int(round(lat * 1e7)),
            int(round(lon * 1e7)),
            int(round(alt * 1000)),
            n,
            e,
            d,
            [1.0, 0.0, 0.0, 0.0],
            0.0,
            0.0,
            0.0,
        )

    def autopilot_version(self):
        major, minor, patch = FIRMWARE_VERSION
        sw = (major << 24) | (minor << 16) | (patch << 8) | m.FIRMWARE_VERSION_TYPE_DEV
        caps = CAPABILITIES | (FENCE_RALLY_CAPABILITIES if getattr(self.v, "geofencing", None) else 0)
        return AUTOPILOT_VERSION(
            caps, sw, 0, 0, 0, list(b"mavsitl\x00"), [0] * 8, [0] * 8, 0, 0, 0x4D53 << 16 | self.server.sysid
        )
