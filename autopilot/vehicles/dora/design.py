"""Gains of seed 001 from a linearisation of the planar model (seed §3-§4, digest §4-§5).

States (x, y, psi, u, v, r) = (north, east, heading, surge, sway, yaw rate), inputs (T1, T2),
outputs (x, y, psi) from GPS and compass (C = [I3 0]). Everything is discrete at the
estimator rate `dt` (the compass period, 0.01 s): the plant is held over a step (zero-order
hold) and the GPS fix is held between its 1 s samples, as a Simulink sample-and-hold would.

- LQR (seed §3.2): Q = diag(Q_x, Q_y, Q_psi, Q_u, Q_v, Q_r), R = r I (seed's start: Q_x = Q_y =
  100, R = I), through autopilot.control.lqr.design (dlqr on the ZOH model).
- Pole-placement observer (seed §4.1): L with eig(Ad - L C) at exp(s_i dt). The seed's Ackermann
  formula is single-output (digest §10 item 14); for three outputs we use python-control's
  `place` (Kautsky-Nichols), the multi-output generalisation.
- Steady-state Kalman (seed §4.2): the limit of the Eq.30-33 recursion, computed with
  python-control `dlqe` (discrete algebraic Riccati), G = I, Q = diag(kf_q) dt (kf_q are
  continuous intensities), R = sensor variances with the GPS one times the steps a fix is held.
- Configuration 3's Kalman takes six measurements (GPS x, y, compass psi and observer 1's
  u, v, r), C = I6, and R = diag(sensor variances, r, r, r): the seed's "the others = 1"
  (§4.2 L256) only makes sense with more than three measurements (digest §5.4). We use r = 100
  (the seed's 1 "adjusted systematically"; with 1 the Kalman follows observer 1's noisy speeds).
- Force states (ours, `disturbance`): the observers' model adds three constant body-axis
  accelerations for the wind force; docs/dora.md measures what they change.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from autopilot.control import lti
from autopilot.control.linearize import linearize
from autopilot.control.lqr import design as lqr_design

STATES = ("x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_rads")
INPUTS = ("t1_n", "t2_n")


class DesignError(ValueError):
    """A DORA gain design was refused; the message says which part and why."""


@dataclass(frozen=True)
class DoraGains:
    """Design choices (the numbers a GCS can change through parameters)."""

    # Seed §3.2 starts at Q(x, y) = 100, R = I and "alters them systematically"; ours (measured
    # over the 600 s wind scenario, seeds 1-8, docs/dora.md):
    # - Q_y = 1000: nose into the wind the sideways error is corrected only through the heading
    #   (no side thruster), so it gets 10x the weight; with the state known exactly the wind
    #   onset's excursion falls from 7.1 to 2.3 m (seed 3).
    # - R = 3: R = 1 makes the thrust chatter on the GPS steps and stops config 1 from failing
    #   (17-18 m); R = 10 leaves config 2 and 3 outside 10 m on 5 and 3 of 8 seeds.
    q_lqr: tuple[float, ...] = (100.0, 1000.0, 0.0, 0.0, 0.0, 0.0)
    r_lqr: float = 3.0
    obs_pole_rads: float = 4.0  # pole placement: poles at -w (1, 1.1, 1.2, ...)
    kf_q: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0, 1.0, 0.1, 1e-2, 1e-2, 1e-3)
    kf_r: tuple[float, ...] = (32.4, 32.4, 0.01)  # GPS sigma^2 (5.69 m), compass 0.1 rad
    kf_r_extra: float = 100.0  # configuration 3: variance of u, v, r
    gps_hold: float = 100.0  # estimator steps per GPS fix
    disturbance: bool = True  # augment with force states (ours)
    dt: float = 0.01

    @property
    def n_obs(self) -> int:
        return 9 if self.disturbance else 6


@dataclass(frozen=True)
class DoraDesign:
    A: np.ndarray
    B: np.ndarray
    Ad: np.ndarray  # observer model (6 or 9 states), zero-order hold at dt
    Bd: np.ndarray
    K: np.ndarray  # (2, 6) LQR, u = -K e
    L_pp: np.ndarray  # (n, 3) pole placement
    L_kf: np.ndarray  # (n, 3) Kalman on (x, y, psi)
    L_kf6: np.ndarray  # (n, 6) Kalman on (x, y, psi, u, v, r)
    lqr_poles: np.ndarray  # discrete closed-loop eigenvalues
    obs_poles: np.ndarray  # discrete eigenvalues of Ad - L C for the three gains
    kf_poles: np.ndarray
    kf6_poles: np.ndarray
    B_ff: np.ndarray  # (2, 3) thrust that cancels a force estimate, pinv of B's lower rows
    gains: DoraGains

    @property
    def ctrb_rank(self) -> int:
        return int(np.linalg.matrix_rank(lti.ctrb(self.A, self.B)))


def linear_model(f6: Callable, op: Sequence[float]) -> lti.LinearModel:
    """Central-difference linearisation of the planar model at op with zero thrust (seed §3.1)."""
    return linearize(f6, op, [0.0, 0.0], STATES, INPUTS, name="dora")


def observer_model(sys, disturbance: bool) -> lti.LinearModel:
    """The observers' model: the linearisation, plus (if asked) three constant body-axis
    accelerations d = (d_u, d_v, d_r) that stand for the unknown wind forces."""
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    if not disturbance:
        return lti.LinearModel.of(A, B)
    E = np.vstack([np.zeros((3, 3)), np.eye(3)])
    Aa = np.block([[A, E], [np.zeros((3, 9))]])
    Ba = np.vstack([B, np.zeros((3, 2))])
    return lti.LinearModel.of(Aa, Ba)


def design(sys, gains: DoraGains = DoraGains()) -> DoraDesign:
    g = gains
    n = g.n_obs
    if len(g.q_lqr) != 6 or len(g.kf_q) != 9 or len(g.kf_r) != 3:
        raise DesignError("need 6 LQR weights, 9 Kalman Q and 3 Kalman R entries")
    if not all(np.isfinite(v) for v in (*g.q_lqr, *g.kf_q, *g.kf_r, g.r_lqr, g.kf_r_extra, g.obs_pole_rads)):
        raise DesignError("design numbers must be finite")
    if g.obs_pole_rads <= 0.0:
        raise DesignError(f"observer pole speed must be > 0 rad/s, got {g.obs_pole_rads}")
    if min(g.kf_r) <= 0.0 or g.kf_r_extra <= 0.0 or min(g.kf_q) < 0.0 or g.gps_hold < 1.0:
        raise DesignError("Kalman R must be > 0, Q >= 0 and the GPS hold >= 1 step")
    try:
        lq = lqr_design(sys, g.q_lqr, [g.r_lqr, g.r_lqr], g.dt)
    except ValueError as exc:
        raise DesignError(f"LQR: {exc}") from None
    obs = observer_model(sys, g.disturbance)
    Ad, Bd = lti.c2d_zoh(obs.A, obs.B, g.dt)
    C3 = np.eye(n)[:3]
    C6 = np.eye(n)[:6]
    zd = np.exp(-g.obs_pole_rads * (1.0 + 0.1 * np.arange(n)) * g.dt)
    try:
        with warnings.catch_warnings():
            # scipy's YT iteration warns when its robustness measure stalls; the poles are
            # still exact, which is checked below
            warnings.simplefilter("ignore", UserWarning)
            L_pp = np.asarray(lti.place(Ad.T, C3.T, zd)).T
    except Exception as exc:  # scipy's place_poles raises ValueError and others
        raise DesignError(f"pole placement: {exc}") from None
    got = np.sort_complex(np.linalg.eigvals(Ad - L_pp @ C3))
    if np.max(np.abs(got - np.sort_complex(zd.astype(complex)))) > 1e-6:
        raise DesignError(f"pole placement missed the poles: {got}")
    Qd = np.diag(g.kf_q[:n]) * g.dt
    r_held = [g.kf_r[0] * g.gps_hold, g.kf_r[1] * g.gps_hold, g.kf_r[2]]
    try:
        L_kf, _P, E = lti.dlqe(Ad, np.eye(n), C3, Qd, np.diag(r_held))
        L_kf6, _P6, E6 = lti.dlqe(Ad, np.eye(n), C6, Qd, np.diag([*r_held, g.kf_r_extra, g.kf_r_extra, g.kf_r_extra]))
    except Exception as exc:
        raise DesignError(f"Kalman: {exc}") from None
    B_ff = np.linalg.pinv(np.asarray(sys.B)[3:6])
    return DoraDesign(
        np.asarray(sys.A),
        np.asarray(sys.B),
        Ad,
        Bd,
        np.asarray(lq.Kx),
        L_pp,
        np.asarray(L_kf),
        np.asarray(L_kf6),
        np.asarray(lq.poles),
        np.linalg.eigvals(Ad - L_pp @ C3),
        np.asarray(E),
        np.asarray(E6),
        B_ff,
        g,
    )


def per_axis_ackermann(d: DoraDesign, pole_rads: float) -> DoraDesign:
    """A reading of the seed's single-output Ackermann design (§4.1, digest §10 item 14) for its
    three outputs: one two-state Ackermann observer per axis, x -> (x, u), y -> (y, v),
    psi -> (psi, r), each on its own 2x2 block of Ad with poles at -pole_rads (1, 1.1), the
    couplings between axes ignored in the gain (the prediction still uses the whole Ad).
    Returns `d` with this gain as L_pp (six-state observers only)."""
    import control as ct  # the study's variant only; python-control takes seconds to import

    Ad = d.Ad
    if Ad.shape[0] != 6:
        raise DesignError("per-axis Ackermann is for the seed's six-state observers")
    L = np.zeros((6, 3))
    z = np.exp(-pole_rads * np.array([1.0, 1.1]) * d.gains.dt)
    for i in range(3):
        idx = [i, i + 3]
        L[idx, i] = np.asarray(ct.acker(Ad[np.ix_(idx, idx)].T, np.array([[1.0], [0.0]]), z)).ravel()
    return replace(d, L_pp=L, obs_poles=np.linalg.eigvals(Ad - L @ np.eye(6)[:3]))
