"""Seed 002 reproductions in the seed's idealised setting ("paper mode", digest §10):
instantaneous motors, no saturation, squared rotor speeds of any sign. Built on the plant's
own equations (`Quadcopter.paper_derivatives`) and this project's PID and linearisation."""

from __future__ import annotations

from dataclasses import dataclass, replace

import control as ct
import numpy as np

from autopilot.control.linearize import linearize
from autopilot.control.lti import LinearModel
from autopilot.control.pid import Pid, PidGains
from autopilot.frames import quat_to_euler
from autopilot.sitl.lqr_models import QUAD_STATES, quad_controller_dynamics
from plants.common.integrators import rk4_step
from plants.copter.model import Quadcopter
from plants.copter.seed import SEED_002

# Table 4.1 / 4.2 (seed L1621, L1628): parallel PID on the error, D on the error
ROLL_PID = PidGains(p=58218931.9739, i=59218560.6453, d=13990620.429, imax=1e12)
YAW_PID = PidGains(p=2722530410.3522, i=1588973666.7748, d=1078493934.9564, imax=1e12)
Z_PID = PidGains(p=-150.8644, i=-176.5671, d=-31.6524, imax=1e12)
XY_PID = PidGains(p=-0.029375, i=-0.01519, d=-0.013587, imax=1e12)
# The seed's plant exactly: no motor lag, its tau_z = km*L*sum form, and none of the project's
# assumed translational drag or rotational damping (the seed's equations have neither)
PAPER = replace(SEED_002, motor_tau_s=0.0, yaw_moment_uses_arm=True, drag_cda_m2=0.0, rot_damping_nms=0.0)
# the project's earlier paper mode, which kept its assumed drag and damping (for comparison)
PAPER_DAMPED = replace(SEED_002, motor_tau_s=0.0, yaw_moment_uses_arm=True)
HOVER_ALT_M = 50.0


@dataclass(frozen=True)
class SeedStep:
    rise90_s: float  # the seed's rise time: first time at 90 % of the final value
    overshoot_pct: float
    settling_s: float  # +-5 %


def _metrics(t, y, final) -> SeedStep:
    y = np.asarray(y)
    t = np.asarray(t)
    frac = y / final
    rise = float(t[np.argmax(frac >= 0.9)])
    over = max(0.0, (float(frac.max()) - 1.0) * 100.0)
    outside = np.where(np.abs(frac - 1.0) > 0.05)[0]
    settle = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < len(t) else float(t[0])
    return SeedStep(rise, over, settle)


def _simulate(pid: Pid, measure, mix, target: float, seconds: float, dt: float, params=None) -> SeedStep:
    plant = Quadcopter(params or PAPER)
    x = [0.0, 0.0, -HOVER_ALT_M, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    pid.update(0.0, measure(x), dt)  # running before the step, so D sees the step (on error)
    t, y = [], []
    for k in range(int(seconds / dt)):
        u = pid.update(target, measure(x), dt)
        x = rk4_step(plant.paper_derivatives, k * dt, x, [*mix(u), 0.0, 0.0, 0.0], dt)
        t.append((k + 1) * dt)
        y.append(measure(x))
    return _metrics(t, y, target)


def roll_pid_step(step_rad: float = 0.1, seconds: float = 3.0, dt: float = 1e-4, params=None) -> SeedStep:
    """Check C-5: the Table 4.1 roll PID on a 0.1 rad step (u = w4^2 - w2^2 combination)."""
    s_eq = PAPER.mass_kg * PAPER.gravity_mps2 / (4 * PAPER.kf_n_s2)
    return _simulate(
        Pid(ROLL_PID),
        lambda x: quat_to_euler(x[6:10])[0],
        lambda u: (s_eq, s_eq - u / 2, s_eq, s_eq + u / 2),
        step_rad,
        seconds,
        dt,
        params,
    )


def yaw_pid_step(step_rad: float = 0.1, seconds: float = 3.0, dt: float = 1e-4) -> SeedStep:
    """Check C-6: the Table 4.1 yaw PID on a 0.1 rad step, u = w1^2 - w2^2 + w3^2 - w4^2 into
    the seed's psi'' = km L u / Izz (rotors 1..4 front, right, back, left as the seed's)."""
    s_eq = PAPER.mass_kg * PAPER.gravity_mps2 / (4 * PAPER.kf_n_s2)
    return _simulate(
        Pid(YAW_PID),
        lambda x: quat_to_euler(x[6:10])[2],
        lambda u: (s_eq + u / 4, s_eq - u / 4, s_eq + u / 4, s_eq - u / 4),
        step_rad,
        seconds,
        dt,
    )


def z_pid_step(step_m: float = 0.4, seconds: float = 4.0, dt: float = 1e-4) -> SeedStep:
    """Check C-7: the Table 4.2 z PID, output dU1 in N, error in m, z down (digest C-7)."""
    s_eq = PAPER.mass_kg * PAPER.gravity_mps2 / (4 * PAPER.kf_n_s2)
    k = 1.0 / (4 * PAPER.kf_n_s2)
    return _simulate(Pid(Z_PID), lambda x: x[2] + HOVER_ALT_M, lambda u: (s_eq + u * k,) * 4, step_m, seconds, dt)


def paper_linear_model() -> LinearModel:
    """The plant linearised at hover with the four rotor speeds (rad/s) as inputs, as the seed's LQR."""
    plant = Quadcopter(PAPER)
    f = quad_controller_dynamics(plant, speed_of=lambda w: w)
    w_eq = PAPER.hover_rotor_speed_rads
    return linearize(
        f,
        [0.0, 0.0, -HOVER_ALT_M] + [0.0] * 9,
        [w_eq] * 4,
        QUAD_STATES,
        ("w1_rads", "w2_rads", "w3_rads", "w4_rads"),
        name="paper_hover",
    )


def _seed_q(phi, dphi, th, dth, psi, dpsi, x, dx, y, dy, z, dz):
    return [x, y, z, dx, dy, dz, phi, th, psi, dphi, dth, dpsi]


# (4-1)..(4-6), digest §4.4; the manual Q_d's 13 entries read as (b): positions 1000, velocities 10
SEED_LQR = {
    "manual": (_seed_q(1, 1, 1, 1, 1, 1, 1000, 10, 1000, 10, 1000, 10), 1e-4),
    "GA1": (
        _seed_q(2624.34, 11.31, 51.96, 293.19, 4719.87, 7194.45, 9917.41, 1.03, 9917.41, 1.03, 9917.41, 1.03),
        128.27,
    ),
    "GA2": (
        _seed_q(627.40, 1.08, 8321.00, 1.06, 193.03, 6234.51, 6185.14, 266.1255, 6185.14, 266.1255, 6185.14, 266.1255),
        6.10e-5,
    ),
}


def lqr_xyz_step(name: str, step_m: float = 0.4, seconds: float = 20.0) -> dict[str, SeedStep]:
    """The seed's test: u = -K (x - x_d), a simultaneous 0.4 m step in x, y and z."""
    sys = paper_linear_model()
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    q, r = SEED_LQR[name]
    K, _S, _E = ct.lqr(A, B, np.diag(q), r * np.eye(4))
    xd = np.zeros(12)
    xd[:3] = step_m
    cl = ct.ss(A - B @ K, (B @ K @ xd).reshape(-1, 1), np.eye(12), np.zeros((12, 1)))
    t = np.linspace(0.0, seconds, int(seconds * 2000) + 1)
    y = ct.forced_response(cl, t, np.ones_like(t)).outputs
    return {ax: _metrics(t[1:], y[i][1:], step_m) for i, ax in enumerate("xyz")}


def attitude_step_linear(axis: str = "roll", step_rad: float = 0.1) -> SeedStep:
    """C-5 / C-6 on the seed's own design model G = kf L / (Ixx s^2) (roll) or km L / (Izz s^2)
    (yaw) with the Table 4.1 gains as a parallel PID on the error, closed loop
    T = (a s^2 + b s + c)/(s^3 + a s^2 + b s + c) ((3-55)-(3-57)): the figures these gains give
    on the seed's design model, whatever the simulator."""
    if axis == "roll":
        g, gains = PAPER.kf_n_s2 * PAPER.arm_m / PAPER.ixx_kgm2, ROLL_PID
    else:
        g, gains = PAPER.km_nm_s2 * PAPER.arm_m / PAPER.izz_kgm2, YAW_PID
    a, b, c = gains.d * g, gains.p * g, gains.i * g
    cl = ct.tf([a, b, c], [1.0, a, b, c])
    t = np.linspace(0.0, 3.0, 30001)
    y = ct.step_response(cl, t).outputs.reshape(-1) * step_rad
    return _metrics(t[1:], y[1:], step_rad)


@dataclass(frozen=True)
class XyzRun:
    t: np.ndarray
    pos: np.ndarray  # (n, 3) x, y, z (z down, m) from the start point
    att: np.ndarray  # (n, 3) roll, pitch, yaw (rad)
    steps: dict  # axis -> SeedStep


def pid_xyz_step(
    step_m: float = 0.4,
    seconds: float = 8.0,
    dt: float = 1e-4,
    xy_error_scale: float = 100.0,
    xy_d_on_measurement: bool = True,
) -> XyzRun:
    """The seed's test for its six PIDs (§4.1): a simultaneous 0.4 m step in x, y and z.

    Wiring (the seed describes it only as six independent PIDs with x and y through the attitude,
    digest §4.2; ours, stated): theta_d = PID_x(e_x), phi_d = -PID_y(e_y) (with x'' = -g theta and
    y'' = +g phi the same-signed gains need the sign flip on y), the x/y error in centimetres
    (`xy_error_scale`; the digest's reading of the gains' scale); z: dU1 = PID_z(e_z) in N with
    e in m, z down; roll, pitch and yaw PIDs (Table 4.1) give the w^2 combinations, the four
    squared speeds solved from (U1/kf, roll, pitch, yaw combinations). The x/y derivative acts on
    the measured velocity (`xy_d_on_measurement`): on the error, the 0.4 m step's derivative
    kick asks for thousands of radians of tilt for one step and the run diverges. The tilt the x/y loops ask
    for takes vertical thrust away, which is how the seed's z differs from the z-only run."""
    p = PAPER
    plant = Quadcopter(p)
    s_eq = p.mass_kg * p.gravity_mps2 / (4 * p.kf_n_s2)
    # rows: sum of w^2; roll w4^2 - w2^2; pitch w1^2 - w3^2; yaw w1^2 - w2^2 + w3^2 - w4^2
    M = np.array([[1, 1, 1, 1], [0, -1, 0, 1], [1, 0, -1, 0], [1, -1, 1, -1]], dtype=float)
    Minv = np.linalg.inv(M)
    pid_x, pid_y, pid_z = Pid(XY_PID), Pid(XY_PID), Pid(Z_PID)
    pid_r, pid_p, pid_w = Pid(ROLL_PID), Pid(ROLL_PID), Pid(YAW_PID)
    x = [0.0, 0.0, -HOVER_ALT_M, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    target = (step_m, step_m, step_m)

    def control(x, tgt):
        px, py, pz = x[0], x[1], x[2] + HOVER_ALT_M
        roll, pitch, yaw = quat_to_euler(x[6:10])
        if xy_d_on_measurement:
            theta_d = xy_pid(0, tgt[0] - px, -x[3])
            phi_d = -xy_pid(1, tgt[1] - py, -x[4])
        else:
            theta_d = pid_x.update(tgt[0] * xy_error_scale, px * xy_error_scale, dt)
            phi_d = -pid_y.update(tgt[1] * xy_error_scale, py * xy_error_scale, dt)
        du1 = pid_z.update(tgt[2], pz, dt)
        ur = pid_r.update(phi_d, roll, dt)
        up = pid_p.update(theta_d, pitch, dt)
        uy = pid_w.update(0.0, yaw, dt)
        sq = Minv @ np.array([4 * s_eq + du1 / p.kf_n_s2, ur, up, uy])
        return [*sq, 0.0, 0.0, 0.0], (roll, pitch, yaw)

    integ = [0.0, 0.0]

    def xy_pid(i, e_m, de_mps):
        e, de = e_m * xy_error_scale, de_mps * xy_error_scale
        integ[i] += e * dt
        return XY_PID.p * e + XY_PID.i * integ[i] + XY_PID.d * de

    control(x, (0.0, 0.0, 0.0))  # the loops run before the step, as in _simulate
    n = int(seconds / dt)
    t = np.empty(n)
    pos = np.empty((n, 3))
    att = np.empty((n, 3))
    for k in range(n):
        u, _ = control(x, target)
        x = rk4_step(plant.paper_derivatives, k * dt, x, u, dt)
        t[k] = (k + 1) * dt
        pos[k] = (x[0], x[1], x[2] + HOVER_ALT_M)
        att[k] = quat_to_euler(x[6:10])
    steps = {ax: _metrics(t, pos[:, i], step_m) for i, ax in enumerate("xyz")}
    return XyzRun(t, pos, att, steps)


# Table 4.11 / Table 4.13 (GA(1), GA(2)) and Table 4.9 (manual): (rise, settling, overshoot %)
SEED_LQR_TABLES = {
    "manual": {"x": (0.3147, 0.3851, 0.0), "y": (0.3293, 0.4037, 0.0), "z": (0.3479, 0.4037, 0.18)},
    "GA1": {"x": (0.4711, 0.7433, 10.65), "y": (0.4711, 0.7433, 10.70), "z": (1.6673, 1.8642, 4.30)},
    "GA2": {"x": (0.0821, 0.0871, 3.11), "y": (0.0821, 0.0921, 0.34), "z": (0.0671, 0.0821, 1.02)},
}


def _stepinfo(t, y, final) -> SeedStep:
    """MATLAB stepinfo's defaults: rise 10 % -> 90 %, settling into +-2 %."""
    frac = np.asarray(y) / final
    t = np.asarray(t)
    rise = float(t[np.argmax(frac >= 0.9)] - t[np.argmax(frac >= 0.1)])
    over = max(0.0, (float(frac.max()) - 1.0) * 100.0)
    outside = np.where(np.abs(frac - 1.0) > 0.02)[0]
    settle = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < len(t) else float(t[0])
    return SeedStep(rise, over, settle)


def lqr_readings(name: str, step_m: float = 0.4, seconds: float = 30.0) -> dict:
    """The seed's LQR `name` under every reading its text leaves open (§4.4 of the digest):
    inputs rotor speeds w (rad/s), squared speeds w^2, or (U1 N, tau_x, tau_y, tau_z N m);
    Q diagonal, or "all elements 1 except the diagonal" read literally; metrics ours (first
    time at 90 %, +-5 %) or MATLAB stepinfo's (10-90 %, +-2 %). Returns
    {(inputs, q_form, metric): {axis: SeedStep}} for the closed loops that are stable."""
    p = PAPER
    sys = paper_linear_model()
    A, Bw = np.asarray(sys.A), np.asarray(sys.B)
    w_eq = p.hover_rotor_speed_rads
    Bw2 = Bw / (2.0 * w_eq)
    kf, L, km = p.kf_n_s2, p.arm_m, p.km_nm_s2
    mix = np.array([[kf] * 4, [0, -kf * L, 0, kf * L], [kf * L, 0, -kf * L, 0], [km * L, -km * L, km * L, -km * L]])
    inputs = {"w": Bw, "w2": Bw2, "U": Bw2 @ np.linalg.inv(mix)}
    q, r = SEED_LQR[name]
    t = np.linspace(0.0, seconds, int(seconds * 2000) + 1)
    xd = np.zeros(12)
    xd[:3] = step_m
    out = {}
    for bname, B in inputs.items():
        for qform in ("diag", "ones"):
            Q = np.diag(q) if qform == "diag" else np.ones((12, 12)) + np.diag(np.asarray(q) - 1.0)
            try:
                K, _S, _E = ct.lqr(A, B, Q, r * np.eye(4))
            except Exception:  # noqa: BLE001  (a reading the Riccati solver rejects)
                continue
            Acl = A - B @ K
            if np.max(np.linalg.eigvals(Acl).real) >= 0.0:
                continue
            cl = ct.ss(Acl, (B @ K @ xd).reshape(-1, 1), np.eye(12), np.zeros((12, 1)))
            y = ct.forced_response(cl, t, np.ones_like(t)).outputs
            for metric, fn in (("ours", _metrics), ("stepinfo", _stepinfo)):
                out[(bname, qform, metric)] = {ax: fn(t[1:], y[i][1:], step_m) for i, ax in enumerate("xyz")}
    return out
