"""Linear models and the design routines the vehicles need at build time, on scipy.linalg only.

python-control takes seconds to import (it pulls in scipy.signal, scipy.stats and
matplotlib); a vehicle that designs its laws before its first HEARTBEAT cannot pay that. The
routines here make the same scipy.linalg calls python-control 0.10 makes underneath (with no
slycot installed, its only back end here), in the same order, so they return the same bits:
tests/unit/test_lti.py holds them equal to `control.c2d`, `lqr`, `dlqr`, `dlqe` and `place`.

`LinearModel` carries what the designs read of a `control.StateSpace` (A, B, C, D, sizes and
signal labels); `to_statespace()` gives the python-control object for analyses that want one.
Pole placement needs scipy.signal (about half a second to import) and iterates for as long
again, so `place` imports it only to compute a gain its on-disk memo does not hold."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from autopilot.control import design_cache


@dataclass(frozen=True, eq=False)
class LinearModel:
    """dx/dt = A x + B u, y = C x + D u with named states, inputs and outputs."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_labels: tuple[str, ...]
    input_labels: tuple[str, ...]
    output_labels: tuple[str, ...]
    name: str = "linear"

    @classmethod
    def of(
        cls,
        A,
        B,
        C=None,
        D=None,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
        name: str = "linear",
    ) -> LinearModel:
        """Float copies of the matrices; C defaults to I (full-state output), D to zeros,
        labels to x[i], u[i], y[i] as python-control names them."""
        A = np.array(A, dtype=float, ndmin=2)
        B = np.array(B, dtype=float, ndmin=2)
        n, m = A.shape[0], B.shape[1]
        C = np.eye(n) if C is None else np.array(C, dtype=float, ndmin=2)
        p = C.shape[0]
        D = np.zeros((p, m)) if D is None else np.array(np.broadcast_to(np.asarray(D, dtype=float), (p, m)))
        if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n:
            raise ValueError(f"inconsistent shapes A {A.shape}, B {B.shape}, C {C.shape}")
        return cls(
            A,
            B,
            C,
            D,
            tuple(states) if states is not None else tuple(f"x[{i}]" for i in range(n)),
            tuple(inputs) if inputs is not None else tuple(f"u[{i}]" for i in range(m)),
            tuple(outputs) if outputs is not None else tuple(f"y[{i}]" for i in range(p)),
            name,
        )

    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        return self.C.shape[0]

    def to_statespace(self):
        """The same model as a python-control StateSpace (imports python-control)."""
        import control as ct

        return ct.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=list(self.state_labels),
            inputs=list(self.input_labels),
            outputs=list(self.output_labels),
            name=self.name,
        )


def c2d_zoh(A, B, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation: (Ad, Bd) from expm(dt [[A, B], [0, 0]]), as
    scipy.signal.cont2discrete (behind `control.c2d(..., method="zoh")`) computes it."""
    from scipy.linalg import expm

    A = np.array(A, dtype=float, ndmin=2)
    B = np.array(B, dtype=float, ndmin=2)
    n, m = A.shape[0], B.shape[1]
    em = np.vstack((np.hstack((A, B)), np.zeros((m, n + m))))
    ms = expm(dt * em)[:n, :]
    return ms[:, :n], ms[:, n:]


def lqr(A, B, Q, R) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous LQR (K, S, E): S solves the CARE, K = R^-1 B' S, E = eig(A - B K)
    (`control.lqr`)."""
    from scipy.linalg import solve_continuous_are

    A, B, Q, R = _matrices(A, B, Q, R)
    S = solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ S)
    E, _ = np.linalg.eig(A - B @ K)
    return K, S, E


def dlqr(A, B, Q, R) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discrete LQR (K, S, E): S solves the DARE, K = (B' S B + R)^-1 B' S A, E = eig(A - B K)
    (`control.dlqr`, which passes a zero cross weight)."""
    from scipy.linalg import eigvals, solve, solve_discrete_are

    A, B, Q, R = _matrices(A, B, Q, R)
    N = np.zeros((Q.shape[0], R.shape[1]))
    S = solve_discrete_are(A, B, Q, R, e=None, s=N)
    K = solve(B.T @ S @ B + R, B.T @ S @ A + N.T)
    return K, S, eigvals(A - B @ K)


def dlqe(A, G, C, QN, RN) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steady-state discrete Kalman gain (L, P, E) for x+ = A x + G w, y = C x + v with
    cov(w) = QN, cov(v) = RN: the dual DARE, E = eig(A - L C) (`control.dlqe`)."""
    from scipy.linalg import eigvals, solve, solve_discrete_are

    A, G, C, QN, RN = _matrices(A, G, C, QN, RN)
    At, Ct = A.T, C.T
    P = solve_discrete_are(At, Ct, G @ QN @ G.T, RN, e=None, s=None)
    LT = solve(Ct.T @ P @ Ct + RN, Ct.T @ P @ At)
    return LT.T, P, eigvals(At - Ct @ LT)


def place(A, B, poles: Sequence[complex], memo: bool = True) -> np.ndarray:
    """K with eig(A - B K) = poles by scipy's robust (Yang-Tits) placement, as `control.place`.
    The iteration and scipy.signal's import take about a second, so the gain is memoised on
    disk by its inputs (design_cache); a stored gain is used only if it places the poles."""
    import scipy

    A, B = _matrices(A, B)
    p = np.atleast_1d(np.squeeze(np.asarray(poles)))
    name = design_cache.key("place-yt", scipy.__version__, A, B, p.astype(complex)) if memo else None
    K = design_cache.load(name, (B.shape[1], A.shape[0])) if name else None
    if K is not None and _places(A, B, K, p):
        return K
    from scipy.signal import place_poles

    # place_poles gives a strided view; the memo gives back a C-ordered array. Products with
    # the two layouts take different BLAS paths and differ in the last bits, so a fresh design
    # is made C-ordered too: the first launch on a machine flies the bits of every later one
    K = np.ascontiguousarray(place_poles(A, B, p, method="YT").gain_matrix)
    if name:
        design_cache.store(name, K)
    return K


def _places(A: np.ndarray, B: np.ndarray, K: np.ndarray, poles: np.ndarray) -> bool:
    """eig(A - B K) are the poles (to 1e-6 of their size, the placement's own check)."""
    if not np.all(np.isfinite(K)):
        return False
    got = np.sort_complex(np.linalg.eigvals(A - B @ K))
    want = np.sort_complex(poles.astype(complex))
    return bool(np.all(np.abs(got - want) <= 1e-6 * np.maximum(1.0, np.abs(want))))


def ctrb(A, B) -> np.ndarray:
    """The controllability matrix [B, AB, ..., A^(n-1) B]."""
    A, B = _matrices(A, B)
    cols = [B]
    for _ in range(A.shape[0] - 1):
        cols.append(A @ cols[-1])
    return np.hstack(cols)


def _matrices(*Ms) -> list[np.ndarray]:
    return [np.array(M, dtype=float, ndmin=2) for M in Ms]
