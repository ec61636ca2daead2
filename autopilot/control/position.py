"""Position controller after AC_PosControl: position P (sqrt shaper) -> velocity PID ->
acceleration -> lean angles (XY) or throttle through an acceleration PID (Z)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.control.attitude import sqrt_controller
from autopilot.control.pid import Pid, PidGains

GRAVITY_MPS2 = 9.80665


@dataclass(frozen=True)
class PositionGains:
    pos_xy_p: float
    vel_xy: PidGains  # per axis, m/s error -> m/s^2
    pos_z_p: float
    vel_z_p: float
    accel_z: PidGains  # m/s^2 error -> throttle fraction
    accel_xy_max_mps2: float
    accel_z_max_mps2: float
    angle_max_rad: float
    hover_throttle: float


class PositionController:
    def __init__(self, gains: PositionGains) -> None:
        self.gains = gains
        self.vel_pid_n = Pid(gains.vel_xy)
        self.vel_pid_e = Pid(gains.vel_xy)
        self.accel_pid_z = Pid(gains.accel_z)
        self.vel_target_ned = [0.0, 0.0, 0.0]
        self.accel_target_ned = [0.0, 0.0, 0.0]
        self.limit_xy = False

    def set_gains(self, gains: PositionGains) -> None:
        self.gains = gains
        self.vel_pid_n.set_gains(gains.vel_xy)
        self.vel_pid_e.set_gains(gains.vel_xy)
        self.accel_pid_z.set_gains(gains.accel_z)

    def reset_xy(self) -> None:
        self.vel_pid_n.reset()
        self.vel_pid_e.reset()

    def reset_z(self, throttle_now: float | None = None) -> None:
        self.accel_pid_z.reset()
        if throttle_now is not None:
            self.accel_pid_z.set_integrator(throttle_now - self.gains.hover_throttle)

    # -- XY ---------------------------------------------------------------------------------
    def update_xy(
        self,
        pos_ne,
        vel_ne,
        yaw: float,
        pos_target_ne,
        vel_ff_ne,
        dt_s: float,
        speed_max_mps: float = 0.0,
        accel_ff_ne=(0.0, 0.0),
    ) -> tuple[float, float]:
        """Lean-angle targets (roll, pitch in rad) to track a position (and velocity) target."""
        g = self.gains
        en, ee = pos_target_ne[0] - pos_ne[0], pos_target_ne[1] - pos_ne[1]
        dist = math.hypot(en, ee)
        vn = ve = 0.0
        if dist > 1e-6:
            v = sqrt_controller(dist, g.pos_xy_p, g.accel_xy_max_mps2)
            if speed_max_mps > 0.0:
                v = min(v, speed_max_mps)
            vn, ve = v * en / dist, v * ee / dist
        vn += vel_ff_ne[0]
        ve += vel_ff_ne[1]
        return self.update_vel_xy(vel_ne, yaw, (vn, ve), dt_s, accel_ff_ne)

    def update_vel_xy(
        self, vel_ne, yaw: float, vel_target_ne, dt_s: float, accel_ff_ne=(0.0, 0.0)
    ) -> tuple[float, float]:
        g = self.gains
        self.vel_target_ned[0], self.vel_target_ned[1] = vel_target_ne
        an = self.vel_pid_n.update(vel_target_ne[0], vel_ne[0], dt_s, self.limit_xy) + accel_ff_ne[0]
        ae = self.vel_pid_e.update(vel_target_ne[1], vel_ne[1], dt_s, self.limit_xy) + accel_ff_ne[1]
        amax = GRAVITY_MPS2 * math.tan(g.angle_max_rad)
        a = math.hypot(an, ae)
        self.limit_xy = a > amax
        if self.limit_xy:
            an, ae = an * amax / a, ae * amax / a
        self.accel_target_ned[0], self.accel_target_ned[1] = an, ae
        cy, sy = math.cos(yaw), math.sin(yaw)
        a_fwd = an * cy + ae * sy
        a_right = -an * sy + ae * cy
        pitch = math.atan(-a_fwd / GRAVITY_MPS2)
        roll = math.atan(a_right * math.cos(pitch) / GRAVITY_MPS2)
        return roll, pitch

    # -- Z ----------------------------------------------------------------------------------
    def z_velocity_for(
        self, pd: float, pd_target: float, vel_ff_d: float, climb_max_mps: float, descent_max_mps: float
    ) -> float:
        v = sqrt_controller(pd_target - pd, self.gains.pos_z_p, self.gains.accel_z_max_mps2) + vel_ff_d
        return max(-climb_max_mps, min(descent_max_mps, v))

    def update_z_vel(
        self,
        vd: float,
        accel_d_meas: float,
        vd_target: float,
        tilt_cos: float,
        dt_s: float,
        limit_lower: bool,
        limit_upper: bool,
    ) -> float:
        """Throttle (collective thrust fraction) to track a down-velocity target."""
        g = self.gains
        self.vel_target_ned[2] = vd_target
        a_t = g.vel_z_p * (vd_target - vd)
        a_t = max(-g.accel_z_max_mps2, min(g.accel_z_max_mps2, a_t))
        self.accel_target_ned[2] = a_t
        # the PID works on upward acceleration; its integrator holds the hover-throttle error
        up_t, up_m = -a_t, -accel_d_meas
        pid = self.accel_pid_z
        pushing_up = (up_t - up_m) > 0.0
        limit = (limit_upper and pushing_up) or (limit_lower and not pushing_up)
        out = pid.update(up_t, up_m, dt_s, limit)
        thr = g.hover_throttle + out
        return thr / max(tilt_cos, 0.5)
