"""Discrete LQR with integral action, designed at the controller's rate (python-control's
numerics through autopilot.control.lti, without importing python-control).

Model: x_{k+1} = Ad x_k + Bd u_k (zero-order hold of the continuous plant at dt), augmented
with integrators z_{k+1} = z_k + dt (Ci x_k - r) of chosen outputs. Law:
u = u_trim - Kx (x - x_ref) - Kz z, saturated to [u_min, u_max]; the integrators stop
growing while an actuator is saturated in the direction they push (anti-windup)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from autopilot.control import lti


class LqrDesignError(ValueError):
    """A design was refused (uncontrollable, not stabilising or non-finite); the message says why."""


@dataclass(frozen=True)
class LqrDesign:
    Kx: np.ndarray  # (m, n)
    Kz: np.ndarray  # (m, ni)
    Ci: np.ndarray  # (ni, n) outputs that are integrated
    dt: float
    poles: np.ndarray  # closed-loop eigenvalues (discrete)
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]


def design(sys, Q: Sequence[float], R: Sequence[float], dt: float, integrate: Sequence[int] = ()) -> LqrDesign:
    """sys: an lti.LinearModel or a control.StateSpace. Q: weights of the states then of the
    integrators; R: weights of the inputs (diagonals)."""
    n, m = sys.nstates, sys.ninputs
    ni = len(integrate)
    Q = np.asarray(Q, dtype=float)
    R = np.asarray(R, dtype=float)
    if Q.shape != (n + ni,) or R.shape != (m,):
        raise LqrDesignError(f"Q needs {n + ni} weights and R {m}; got {Q.size} and {R.size}")
    if not (np.all(np.isfinite(Q)) and np.all(np.isfinite(R))) or np.any(Q < 0) or np.any(R <= 0):
        raise LqrDesignError("weights must be finite, Q >= 0 and R > 0")
    Ad, Bd = lti.c2d_zoh(sys.A, sys.B, dt)
    Ci = np.zeros((ni, n))
    for k, i in enumerate(integrate):
        Ci[k, i] = 1.0
    Aa = np.block([[Ad, np.zeros((n, ni))], [dt * Ci, np.eye(ni)]])
    Ba = np.vstack([Bd, np.zeros((ni, m))])
    _check_controllable(
        np.block([[np.asarray(sys.A), np.zeros((n, ni))], [Ci, np.zeros((ni, ni))]]),
        np.vstack([np.asarray(sys.B), np.zeros((ni, m))]),
    )
    try:
        K, _S, E = lti.dlqr(Aa, Ba, np.diag(Q), np.diag(R))
    except Exception as exc:  # scipy raises several types from the Riccati solver
        raise LqrDesignError(f"Riccati solution failed: {exc}") from None
    K = np.asarray(K)
    E = np.asarray(E)
    if not np.all(np.isfinite(K)):
        raise LqrDesignError("gain is not finite")
    if np.max(np.abs(E)) >= 1.0 - 1e-9:  # a pole on the unit circle holds an error forever
        raise LqrDesignError(f"closed loop not stable: |pole| max {np.max(np.abs(E)):.6f} >= 1")
    return LqrDesign(K[:, :n], K[:, n:], Ci, dt, E, tuple(sys.state_labels), tuple(sys.input_labels))


def _check_controllable(A: np.ndarray, B: np.ndarray) -> None:
    """PBH test, rank [A - lambda I, B] = n at every eigenvalue (robust where the Kalman
    matrix [B, AB, ...] is too ill-conditioned to rank, as with many poles at zero)."""
    n = A.shape[0]
    scale = max(1.0, np.abs(A).max(), np.abs(B).max())
    for lam in np.linalg.eigvals(A):
        M = np.hstack([A - lam * np.eye(n), B])
        sv = np.linalg.svd(M, compute_uv=False)
        rank = int(np.sum(sv > 1e-9 * scale))
        if rank < n:
            raise LqrDesignError(f"(A, B) is not controllable: mode at s = {lam:.4g} has rank {rank} of {n}")


class LqrController:
    """Runs a design: `update(x, x_ref, r_int)` returns the saturated input vector."""

    def __init__(self, d: LqrDesign, u_trim: Sequence[float], u_min: Sequence[float], u_max: Sequence[float]) -> None:
        self.d = d
        self.u_trim = np.asarray(u_trim, dtype=float)
        self.u_min = np.asarray(u_min, dtype=float)
        self.u_max = np.asarray(u_max, dtype=float)
        self.z = np.zeros(d.Kz.shape[1])
        self.saturated = np.zeros(len(self.u_trim), dtype=bool)

    def set_design(self, d: LqrDesign) -> None:
        """New gains; integrators re-seeded so the output does not jump."""
        u_now = self.last_u if hasattr(self, "last_u") else self.u_trim
        e = getattr(self, "_last_e", np.zeros(d.Kx.shape[1]))
        self.d = d
        self.seed(e, u_now)

    def reset(self) -> None:
        self.z[:] = 0.0

    def unsaturated(self, e: np.ndarray) -> np.ndarray:
        return self.u_trim - self.d.Kx @ e - self.d.Kz @ self.z

    def seed(self, e: np.ndarray, u_now: Sequence[float]) -> None:
        """Set the integrators so that the law gives u_now for state error e (bumpless)."""
        Kz = self.d.Kz
        if Kz.size == 0:
            return
        target = self.u_trim - self.d.Kx @ e - np.asarray(u_now, dtype=float)
        self.z = np.linalg.lstsq(Kz, target, rcond=None)[0]

    def update(self, e: np.ndarray, int_err: np.ndarray, u_ff: np.ndarray | None = None) -> np.ndarray:
        """e = x - x_ref; int_err = the integrated outputs' error this step; u_ff a
        reference feed-forward added to the input before saturation."""
        self._last_e = e
        u = self.unsaturated(e)
        if u_ff is not None:
            u = u + u_ff
        sat_hi = u > self.u_max
        sat_lo = u < self.u_min
        self.saturated = sat_hi | sat_lo
        uc = np.minimum(np.maximum(u, self.u_min), self.u_max)
        if self.z.size:
            dz = self.d.dt * int_err
            # the change of u the integrator step would cause; drop the components that
            # push a saturated actuator further
            du = -self.d.Kz @ dz
            if np.any((sat_hi & (du > 0)) | (sat_lo & (du < 0))):
                dz = np.zeros_like(dz)
            self.z = self.z + dz
        self.last_u = uc
        return uc
