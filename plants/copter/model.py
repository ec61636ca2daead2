"""Seed 002 quadcopter: 6-DoF rigid body in NED with motor lag, drag and ground contact.

State x (17): position NED (m), velocity NED (m/s), attitude quaternion body->NED (w, x, y, z),
body rates FRD (rad/s), rotor speeds (rad/s). Inputs u (7): four motor commands in 0..1
(fraction of full thrust) and the wind velocity NED (m/s). Pure: no RNG, clock or I/O.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

from autopilot.airframe import RotorLayout, plus_layout
from plants.copter.seed import SEED_002, QuadcopterParams

STATE_NAMES = ("pn_m", "pe_m", "pd_m", "vn_mps", "ve_mps", "vd_mps",
               "qw", "qx", "qy", "qz", "p_rads", "q_rads", "r_rads",
               "w1_rads", "w2_rads", "w3_rads", "w4_rads")
INPUT_NAMES = ("m1_norm", "m2_norm", "m3_norm", "m4_norm",
               "wind_n_mps", "wind_e_mps", "wind_d_mps")

GROUND_FRICTION_PER_S = 20.0   # horizontal velocity decay while resting on the ground


class Quadcopter:
    """Truth physics of the seed 002 airframe; see plants/copter/seed.py."""

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, params: QuadcopterParams = SEED_002,
                 layout: RotorLayout | None = None) -> None:
        self.params = params
        self.layout = layout or plus_layout(params.arm_m)
        p = params
        self._km_eff = p.km_nm_s2 * (p.arm_m if p.yaw_moment_uses_arm else 1.0)
        self._wmax = p.rotor_speed_max_rads
        self._wc_key: tuple | None = None
        self._lag_dt = -1.0
        self._lag = (1.0, 1.0)
        self._wc = (0.0, 0.0, 0.0, 0.0)
        self._rigid, self._rk4, self._rigid_sq = _make_rigid(p, self.layout, self._km_eff)

    # -- model ------------------------------------------------------------------------------
    def initial_state(self, yaw_rad: float = 0.0) -> list[float]:
        """At rest on the ground at the origin, motors stopped."""
        h = 0.5 * yaw_rad
        return [0.0] * 6 + [math.cos(h), 0.0, 0.0, math.sin(h)] + [0.0] * 7

    def rotor_speed_command(self, cmd: float) -> float:
        """Commanded rotor speed for a thrust-fraction command (thrust-linearised ESC)."""
        if not cmd > 0.0:          # also catches NaN
            return 0.0
        if cmd >= 1.0:
            return self._wmax
        return self._wmax * math.sqrt(cmd)

    def derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """dx/dt for state x and input u (see module docstring)."""
        return self._deriv(t_s, x, (*u, *self._speed_commands(u)))

    def specific_force_frd(self, x: Sequence[float], u: Sequence[float]) -> tuple[float, float, float]:
        """What an ideal accelerometer at the centre of mass reads (m/s^2, FRD): the
        non-gravitational acceleration (thrust, drag, ground reaction) in the body frame."""
        d = self._deriv(0.0, x, (*u, *self._speed_commands(u)))
        g = self.params.gravity_mps2
        qw, qx, qy, qz = x[6], x[7], x[8], x[9]
        fn, fe, fd = d[3], d[4], d[5] - g
        return ((1 - 2 * (qy * qy + qz * qz)) * fn + 2 * (qx * qy + qw * qz) * fe + 2 * (qx * qz - qw * qy) * fd,
                2 * (qx * qy - qw * qz) * fn + (1 - 2 * (qx * qx + qz * qz)) * fe + 2 * (qy * qz + qw * qx) * fd,
                2 * (qx * qz + qw * qy) * fn + 2 * (qy * qz - qw * qx) * fe + (1 - 2 * (qx * qx + qy * qy)) * fd)

    def paper_derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """The seed's idealised model (digest §10 "paper mode"): 13 rigid-body states, inputs
        the four squared rotor speeds (rad^2/s^2, any sign, no limit, no lag) then the wind."""
        return self._rigid_sq(x, u[:4], u)

    def _speed_commands(self, u: Sequence[float]) -> tuple[float, float, float, float]:
        key = (u[0], u[1], u[2], u[3])
        if key != self._wc_key:             # commands change at the control rate only
            c = self.rotor_speed_command
            self._wc_key, self._wc = key, (c(u[0]), c(u[1]), c(u[2]), c(u[3]))
        return self._wc

    def _deriv(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """Derivatives with u extended by the four commanded rotor speeds (u[7:11])."""
        out = self._rigid(x, x[13:17], u)
        tau = self.params.motor_tau_s
        if tau > 0.0:
            out += [(u[7] - x[13]) / tau, (u[8] - x[14]) / tau, (u[9] - x[15]) / tau, (u[10] - x[16]) / tau]
        else:
            out += [0.0, 0.0, 0.0, 0.0]
        return out

    def _rigid_deriv(self, x: Sequence[float], w: Sequence[float], u: Sequence[float]) -> list[float]:
        """Derivatives of the 13 rigid-body states for rotor speeds w (see _make_rigid)."""
        return self._rigid(x, w, u)

    # -- stepping ---------------------------------------------------------------------------
    def step(self, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
        """Advance one fixed step: the rigid body by classic RK4, the linear first-order motor
        lag by its exact solution (the command is held over the step, so the rotor speed at
        the RK4 stages is known in closed form). Then apply the ground and quaternion
        constraints."""
        wc = self._speed_commands(u)
        tau = self.params.motor_tau_s
        if tau > 0.0:
            if dt_s != self._lag_dt:
                self._lag_dt = dt_s
                self._lag = (math.exp(-0.5 * dt_s / tau), math.exp(-dt_s / tau))
            ah, a1 = self._lag
            w0 = x[13:17]
            wh = [c + (w - c) * ah for w, c in zip(w0, wc)]
            w1 = [c + (w - c) * a1 for w, c in zip(w0, wc)]
        else:
            w0 = wh = w1 = list(wc)
        xn = self._rk4(x, w0, wh, w1, u, dt_s)
        xn.extend(w1)
        return self.constrain(xn)

    def constrain(self, x: list[float]) -> list[float]:
        """Renormalise the quaternion; keep the body on or above the ground."""
        n = math.sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9])
        x[6] /= n; x[7] /= n; x[8] /= n; x[9] /= n
        if x[2] >= 0.0:
            x[2] = 0.0
            if x[5] > 0.0:
                x[5] = 0.0
            if self.thrust_n(x) < self.params.mass_kg * self.params.gravity_mps2:
                # sitting on its legs: level, no rotation, keep heading
                yaw = math.atan2(2 * (x[6] * x[9] + x[7] * x[8]), 1 - 2 * (x[8] ** 2 + x[9] ** 2))
                x[6], x[7], x[8], x[9] = math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)
                x[10] = x[11] = x[12] = 0.0
        for i in range(13, 17):
            if x[i] < 0.0:
                x[i] = 0.0
        return x

    def thrust_n(self, x: Sequence[float]) -> float:
        kf = self.params.kf_n_s2
        return kf * (x[13] ** 2 + x[14] ** 2 + x[15] ** 2 + x[16] ** 2)


def _make_rigid(p: QuadcopterParams, layout: RotorLayout, km: float):
    """The rigid-body equations with every constant bound in closures. Returns
    `rigid(x, w, u)` (the 13 derivatives for rotor speeds w) and `rk4(x, w0, wh, w1, u, dt)`,
    classic RK4 unrolled over scalars because it is the simulator's hot path (about 2x faster
    than the generic integrator; a test holds the two equal)."""
    kf, m, g = p.kf_n_s2, p.mass_kg, p.gravity_mps2
    kdrag = 0.5 * p.air_density_kgpm3 * p.drag_cda_m2 / m
    ixx, iyy, izz, c = p.ixx_kgm2, p.iyy_kgm2, p.izz_kgm2, p.rot_damping_nms
    (ry1, ry2, ry3, ry4) = (r.y_m for r in layout.rotors)
    (rx1, rx2, rx3, rx4) = (r.x_m for r in layout.rotors)
    (rz1, rz2, rz3, rz4) = (r.yaw_sign for r in layout.rotors)
    fric = GROUND_FRICTION_PER_S
    sqrt = math.sqrt
    kyz, kzx, kxy = (izz - iyy), (ixx - izz), (iyy - ixx)

    def forces_sq(s1, s2, s3, s4):
        """Thrust acceleration and torques from squared rotor speeds (any sign in paper mode)."""
        return (kf * (s1 + s2 + s3 + s4) / m, -kf * (ry1 * s1 + ry2 * s2 + ry3 * s3 + ry4 * s4),
                kf * (rx1 * s1 + rx2 * s2 + rx3 * s3 + rx4 * s4), km * (rz1 * s1 + rz2 * s2 + rz3 * s3 + rz4 * s4))

    def forces(w):
        w1, w2, w3, w4 = w
        s1, s2, s3, s4 = w1 * w1, w2 * w2, w3 * w3, w4 * w4     # forces_sq inlined: hot path
        return (kf * (s1 + s2 + s3 + s4) / m, -kf * (ry1 * s1 + ry2 * s2 + ry3 * s3 + ry4 * s4),
                kf * (rx1 * s1 + rx2 * s2 + rx3 * s3 + rx4 * s4), km * (rz1 * s1 + rz2 * s2 + rz3 * s3 + rz4 * s4))

    def deriv(pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr, f, un, ue, ud):
        tm, tx, ty, tz = f
        an, ae, ad = vn - un, ve - ue, vd - ud
        kd = kdrag * sqrt(an * an + ae * ae + ad * ad)
        acc_n = -2 * (qx * qz + qw * qy) * tm - kd * an
        acc_e = -2 * (qy * qz - qw * qx) * tm - kd * ae
        acc_d = -(1 - 2 * (qx * qx + qy * qy)) * tm - kd * ad + g
        if pd >= 0.0 and acc_d >= 0.0 and vd >= 0.0:
            # resting on the ground: the normal force cancels the push, friction stops sliding
            acc_d = 0.0
            acc_n -= fric * vn
            acc_e -= fric * ve
        return (acc_n, acc_e, acc_d,
                0.5 * (-qx * wp - qy * wq - qz * wr), 0.5 * (qw * wp + qy * wr - qz * wq),
                0.5 * (qw * wq - qx * wr + qz * wp), 0.5 * (qw * wr + qx * wq - qy * wp),
                (tx - c * wp - kyz * wq * wr) / ixx, (ty - c * wq - kzx * wp * wr) / iyy,
                (tz - c * wr - kxy * wp * wq) / izz)

    def rk4(x, w0, wh, w1, u, dt):
        pn, pe, pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr = x[:13]
        un, ue, ud = u[4], u[5], u[6]
        f0, fh, f1 = forces(w0), forces(wh), forces(w1)
        h = 0.5 * dt
        a = deriv(pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr, f0, un, ue, ud)
        # stage 2 state = x + h * k1 (the position derivative is the velocity)
        vn2, ve2, vd2 = vn + h * a[0], ve + h * a[1], vd + h * a[2]
        b = deriv(pd + h * vd, vn2, ve2, vd2, qw + h * a[3], qx + h * a[4], qy + h * a[5], qz + h * a[6],
                  wp + h * a[7], wq + h * a[8], wr + h * a[9], fh, un, ue, ud)
        vn3, ve3, vd3 = vn + h * b[0], ve + h * b[1], vd + h * b[2]
        cc = deriv(pd + h * vd2, vn3, ve3, vd3, qw + h * b[3], qx + h * b[4], qy + h * b[5], qz + h * b[6],
                   wp + h * b[7], wq + h * b[8], wr + h * b[9], fh, un, ue, ud)
        vn4, ve4, vd4 = vn + dt * cc[0], ve + dt * cc[1], vd + dt * cc[2]
        d = deriv(pd + dt * vd3, vn4, ve4, vd4, qw + dt * cc[3], qx + dt * cc[4], qy + dt * cc[5],
                  qz + dt * cc[6], wp + dt * cc[7], wq + dt * cc[8], wr + dt * cc[9], f1, un, ue, ud)
        s = dt / 6.0
        return [pn + s * (vn + 2.0 * (vn2 + vn3) + vn4), pe + s * (ve + 2.0 * (ve2 + ve3) + ve4),
                pd + s * (vd + 2.0 * (vd2 + vd3) + vd4),
                vn + s * (a[0] + 2.0 * (b[0] + cc[0]) + d[0]), ve + s * (a[1] + 2.0 * (b[1] + cc[1]) + d[1]),
                vd + s * (a[2] + 2.0 * (b[2] + cc[2]) + d[2]),
                qw + s * (a[3] + 2.0 * (b[3] + cc[3]) + d[3]), qx + s * (a[4] + 2.0 * (b[4] + cc[4]) + d[4]),
                qy + s * (a[5] + 2.0 * (b[5] + cc[5]) + d[5]), qz + s * (a[6] + 2.0 * (b[6] + cc[6]) + d[6]),
                wp + s * (a[7] + 2.0 * (b[7] + cc[7]) + d[7]), wq + s * (a[8] + 2.0 * (b[8] + cc[8]) + d[8]),
                wr + s * (a[9] + 2.0 * (b[9] + cc[9]) + d[9])]

    def rigid(x, w, u):
        return [x[3], x[4], x[5], *deriv(x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12],
                                         forces(w), u[4], u[5], u[6])]

    def rigid_sq(x, s, u):
        return [x[3], x[4], x[5], *deriv(x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12],
                                         forces_sq(*s), u[4], u[5], u[6])]

    return rigid, rk4, rigid_sq
