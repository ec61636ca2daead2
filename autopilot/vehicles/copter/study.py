"""Seed 002 reproductions in the seed's idealised setting ("paper mode", digest §10):
instantaneous motors, no saturation, squared rotor speeds of any sign. Built on the plant's
own equations (`Quadcopter.paper_derivatives`) and this project's PID and linearisation."""
from __future__ import annotations

from dataclasses import dataclass, replace

import control as ct
import numpy as np

from autopilot.control.linearize import linearize
from autopilot.control.pid import Pid, PidGains
from autopilot.frames import quat_to_euler
from autopilot.sitl.lqr_models import QUAD_STATES, quad_controller_dynamics
from plants.copter.seed import SEED_002
from plants.common.integrators import rk4_step
from plants.copter.model import Quadcopter

# Table 4.1 / 4.2 (seed L1621, L1628): parallel PID on the error, D on the error
ROLL_PID = PidGains(p=58218931.9739, i=59218560.6453, d=13990620.429, imax=1e12)
Z_PID = PidGains(p=-150.8644, i=-176.5671, d=-31.6524, imax=1e12)
PAPER = replace(SEED_002, motor_tau_s=0.0, yaw_moment_uses_arm=True)
HOVER_ALT_M = 50.0


@dataclass(frozen=True)
class SeedStep:
    rise90_s: float           # the seed's rise time: first time at 90 % of the final value
    overshoot_pct: float
    settling_s: float         # +-5 %


def _metrics(t, y, final) -> SeedStep:
    y = np.asarray(y)
    t = np.asarray(t)
    frac = y / final
    rise = float(t[np.argmax(frac >= 0.9)])
    over = max(0.0, (float(frac.max()) - 1.0) * 100.0)
    outside = np.where(np.abs(frac - 1.0) > 0.05)[0]
    settle = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < len(t) else float(t[0])
    return SeedStep(rise, over, settle)


def _simulate(pid: Pid, measure, mix, target: float, seconds: float, dt: float) -> SeedStep:
    plant = Quadcopter(PAPER)
    x = [0.0, 0.0, -HOVER_ALT_M, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    pid.update(0.0, measure(x), dt)       # running before the step, so D sees the step (on error)
    t, y = [], []
    for k in range(int(seconds / dt)):
        u = pid.update(target, measure(x), dt)
        x = rk4_step(plant.paper_derivatives, k * dt, x, [*mix(u), 0.0, 0.0, 0.0], dt)
        t.append((k + 1) * dt)
        y.append(measure(x))
    return _metrics(t, y, target)


def roll_pid_step(step_rad: float = 0.1, seconds: float = 3.0, dt: float = 1e-4) -> SeedStep:
    """Check C-5: the Table 4.1 roll PID on a 0.1 rad step (u = w4^2 - w2^2 combination)."""
    s_eq = PAPER.mass_kg * PAPER.gravity_mps2 / (4 * PAPER.kf_n_s2)
    return _simulate(Pid(ROLL_PID), lambda x: quat_to_euler(x[6:10])[0],
                     lambda u: (s_eq, s_eq - u / 2, s_eq, s_eq + u / 2), step_rad, seconds, dt)


def z_pid_step(step_m: float = 0.4, seconds: float = 4.0, dt: float = 1e-4) -> SeedStep:
    """Check C-7: the Table 4.2 z PID, output dU1 in N, error in m, z down (digest C-7)."""
    s_eq = PAPER.mass_kg * PAPER.gravity_mps2 / (4 * PAPER.kf_n_s2)
    k = 1.0 / (4 * PAPER.kf_n_s2)
    return _simulate(Pid(Z_PID), lambda x: x[2] + HOVER_ALT_M,
                     lambda u: (s_eq + u * k,) * 4, step_m, seconds, dt)


def paper_linear_model() -> ct.StateSpace:
    """The plant linearised at hover with the four rotor speeds (rad/s) as inputs, as the seed's LQR."""
    plant = Quadcopter(PAPER)
    f = quad_controller_dynamics(plant, speed_of=lambda w: w)
    w_eq = PAPER.hover_rotor_speed_rads
    return linearize(f, [0.0, 0.0, -HOVER_ALT_M] + [0.0] * 9, [w_eq] * 4, QUAD_STATES,
                     ("w1_rads", "w2_rads", "w3_rads", "w4_rads"), name="paper_hover")


def _seed_q(phi, dphi, th, dth, psi, dpsi, x, dx, y, dy, z, dz):
    return [x, y, z, dx, dy, dz, phi, th, psi, dphi, dth, dpsi]


# (4-1)..(4-6), digest §4.4; the manual Q_d's 13 entries read as (b): positions 1000, velocities 10
SEED_LQR = {
    "manual": (_seed_q(1, 1, 1, 1, 1, 1, 1000, 10, 1000, 10, 1000, 10), 1e-4),
    "GA1": (_seed_q(2624.34, 11.31, 51.96, 293.19, 4719.87, 7194.45, 9917.41, 1.03, 9917.41, 1.03,
                    9917.41, 1.03), 128.27),
    "GA2": (_seed_q(627.40, 1.08, 8321.00, 1.06, 193.03, 6234.51, 6185.14, 266.1255, 6185.14, 266.1255,
                    6185.14, 266.1255), 6.10e-5),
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
