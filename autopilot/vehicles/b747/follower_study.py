"""Seed 003's remaining linear simulations, with the seed's figures beside ours
(`python -m autopilot compare --plant b747 --scenario open-loop-step|follower`):

- open-loop step (§4.10.1): 0.01 rad on both surfaces from t = 4 s, 50 s (Figs 6-7, no numbers);
- reference follower (§5.10, Eq.54-60): constant v_ref = 0.2 m/s and r_ref = 0.03 rad/s (seed:
  settling about 8.4 s / 8.2 s, overshoot "up to almost 10x"), sinusoidal r_ref = 0.3 sin t
  (seed: lag about 1.3 s, initial overshoot about 30 %), and the same with a constant roll-rate
  gust p_g = 20 rad/s (seed: larger initial overshoot, lag practically unchanged).

The follower law is u = -K x + N y_r with y = [v, r] and N = -[C (A - B K)^-1 B]^-1 (the DC
feedforward that makes the constant reference the steady state), our choice: the seed's own
K_e = inv(C inv(I - A - B K) B) C (L1434-1443) does not give zero steady-state error, which
`seed_ke_steady_state` shows."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from autopilot.vehicles.b747 import design
from plants.b747 import seed as seed

DT_S = 0.01

# the seed's figures (digest §5.7, §6)
SEED_CONSTANT = {"v_settle_s": 8.4, "r_settle_s": 8.2, "overshoot_x": 10.0}
SEED_SINE = {"lag_s": 1.3, "overshoot_pct": 30.0}


def _matrices():
    A, B, Bg = seed.lateral_matrices(seed.SEED_003)
    return np.asarray(A, float), np.asarray(B, float), np.asarray(Bg, float)


def gains() -> dict[str, np.ndarray]:
    A, B, _ = _matrices()
    return {"PP seed Eq.44": np.array(seed.SEED_K_PP), "LQR": design.lqr_gain(A, B, np.eye(4), 10.0 * np.eye(2))}


@dataclass
class Run:
    t: np.ndarray
    x: np.ndarray  # (n, 4) v, p, r, phi
    u: np.ndarray  # (n, 2)
    y_ref: np.ndarray  # (n, 2) v_ref, r_ref


def _simulate(A, B, f_u, f_extra, horizon_s: float, x0=None) -> Run:
    """x' = A x + B u(t, x) + extra(t), classic RK4 at DT_S on the closed loop."""
    n = int(round(horizon_s / DT_S)) + 1
    x = np.zeros(4) if x0 is None else np.array(x0, float)
    X, U = np.empty((n, 4)), np.empty((n, 2))

    def f(t, z):
        return A @ z + B @ f_u(t, z) + f_extra(t)

    h = 0.5 * DT_S
    for k in range(n):
        t = k * DT_S
        X[k], U[k] = x, f_u(t, x)
        k1 = f(t, x)
        k2 = f(t + h, x + h * k1)
        k3 = f(t + h, x + h * k2)
        k4 = f(t + DT_S, x + DT_S * k3)
        x = x + DT_S / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return Run(np.arange(n) * DT_S, X, U, np.zeros((n, 2)))


def open_loop_step(step_rad: float = 0.01, t_step_s: float = 4.0, horizon_s: float = 50.0) -> Run:
    A, B, _ = _matrices()
    return _simulate(A, B, lambda t, x: np.full(2, step_rad if t > t_step_s else 0.0), lambda t: np.zeros(4), horizon_s)


def feedforward(K: np.ndarray) -> np.ndarray:
    A, B, _ = _matrices()
    C = design.C_VR
    return -np.linalg.inv(C @ np.linalg.inv(A - B @ K) @ B)


def seed_ke_steady_state(K: np.ndarray, v_ref: float = 0.2, r_ref: float = 0.03) -> np.ndarray:
    """Steady state [v, p, r, phi] of u = -K (x - x_r) - K_e x_r with the seed's printed K_e."""
    A, B, _ = _matrices()
    C = design.C_VR
    Ke = np.linalg.inv(C @ np.linalg.inv(np.eye(4) - A - B @ K) @ B) @ C
    xr = np.array([v_ref, 0.0, r_ref, 0.0])
    # 0 = (A - B K) x + B (K - Ke) x_r
    return -np.linalg.solve(A - B @ K, B @ (K - Ke) @ xr)


def follow(K: np.ndarray, case: str, horizon_s: float = 200.0) -> Run:
    """case: "constant" (v_ref 0.2, r_ref 0.03), "sine" (r_ref = 0.3 sin t), "sine+gust" (and
    p_g = 20 rad/s through the gust matrix B' of Eq.39-40)."""
    A, B, Bg = _matrices()
    N = feedforward(K)
    if case == "constant":

        def yr(t):
            return np.array([0.2, 0.03])
    elif case in ("sine", "sine+gust"):

        def yr(t):
            return np.array([0.0, 0.3 * np.sin(t)])
    else:
        raise ValueError(f"unknown follower case {case!r}")
    gust = Bg @ np.array([0.0, 20.0, 0.0]) if case == "sine+gust" else np.zeros(4)
    run = _simulate(A, B, lambda t, x: -K @ x + N @ yr(t), lambda t: gust, horizon_s)
    run.y_ref = np.array([yr(t) for t in run.t])
    return run


def settling_s(t, y, final, band: float = 0.02) -> float:
    """Last entry into +-band of the final value; inf if the run ends outside it."""
    out = np.where(np.abs(y - final) > band * abs(final))[0]
    if not out.size:
        return 0.0
    return float(t[out[-1] + 1]) if out[-1] + 1 < len(t) else float("inf")


def constant_metrics(run: Run) -> dict[str, float]:
    v, r = run.x[:, 0], run.x[:, 2]
    return {
        "v_settle_s": settling_s(run.t, v, 0.2),
        "r_settle_s": settling_s(run.t, r, 0.03),
        "v_peak_x": float(np.max(np.abs(v)) / 0.2),
        "r_peak_x": float(np.max(np.abs(r)) / 0.03),
        "v_final": float(v[-1]),
        "r_final": float(r[-1]),
    }


def sine_metrics(run: Run, after_s: float = 150.0) -> dict[str, float]:
    """Lag: the shift that best lines r up with r_ref after `after_s`; overshoot: the first
    peak of |r| against the reference amplitude 0.3."""
    r, ref = run.x[:, 2], run.y_ref[:, 1]
    k0 = int(after_s / DT_S)
    shifts = np.arange(0, int(2.0 * np.pi / DT_S))
    err = [np.mean((r[k0:] - np.roll(ref, s)[k0:]) ** 2) for s in shifts]
    lag = float(shifts[int(np.argmin(err))] * DT_S)
    first = r[: int(2 * np.pi / DT_S)]
    over = (float(np.max(np.abs(first))) / 0.3 - 1.0) * 100.0
    steady_amp = float(np.max(np.abs(r[k0:])))
    return {"lag_s": lag, "overshoot_pct": over, "steady_amp": steady_amp}


def run_open_loop(png_prefix: str) -> str:
    r = open_loop_step()
    lines = [
        "Open-loop step (seed §4.10.1): 0.01 rad on aileron and rudder from t = 4 s, 50 s",
        "(the seed shows Figs 6-7 only, no numbers). At t = 50 s:",
    ]
    for i, (s, unit) in enumerate(zip(("v", "p", "r", "phi"), ("m/s", "rad/s", "rad/s", "rad"))):
        lines.append(f"  {s:4} {r.x[-1, i]:+.4f} {unit}   (largest |{s}| {np.max(np.abs(r.x[:, i])):.4f})")
    _plot(r, f"{png_prefix}-open-loop-step.png", "Open-loop 0.01 rad step at t = 4 s")
    lines.append(f"wrote {png_prefix}-open-loop-step.png")
    return "\n".join(lines)


def run_follower(png_prefix: str) -> str:
    lines = [
        "Reference follower (seed §5.10), u = -K x + N y_r, N = -[C (A - BK)^-1 B]^-1:",
        f"{'gain':16} {'case':10} ours / seed",
    ]
    runs = {}
    for lab, K in gains().items():
        c = follow(K, "constant")
        cm = constant_metrics(c)
        lines.append(
            f"{lab:16} constant   v settles {cm['v_settle_s']:.1f} s / {SEED_CONSTANT['v_settle_s']} s, "
            f"r {cm['r_settle_s']:.1f} s / {SEED_CONSTANT['r_settle_s']} s, peak |v| {cm['v_peak_x']:.1f}x "
            f"|r| {cm['r_peak_x']:.1f}x / 'almost 10x'"
        )
        for case in ("sine", "sine+gust"):
            sm = sine_metrics(follow(K, case))
            lines.append(
                f"{lab:16} {case:10} lag {sm['lag_s']:.2f} s / {SEED_SINE['lag_s']} s, initial overshoot "
                f"{sm['overshoot_pct']:.0f} % / {SEED_SINE['overshoot_pct']:.0f} %"
            )
        runs[lab] = c
    ss = seed_ke_steady_state(np.array(seed.SEED_K_PP))
    lines.append(
        f"the seed's printed K_e with Eq.44: steady v = {ss[0]:.2f} m/s, r = {ss[2]:.2f} rad/s "
        "for refs 0.2 / 0.03 (not a follower)"
    )
    _plot(runs["PP seed Eq.44"], f"{png_prefix}-follower.png", "Follower, constant reference, Eq.44 gain")
    lines.append(f"wrote {png_prefix}-follower.png")
    return "\n".join(lines)


def _plot(run: Run, path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for i, (ax, s) in enumerate(zip(axes, ("v (m/s)", "p (rad/s)", "r (rad/s)", "phi (rad)"))):
        ax.plot(run.t, run.x[:, i])
        if i in (0, 2) and np.any(run.y_ref):
            ax.plot(run.t, run.y_ref[:, 0 if i == 0 else 1], "--")
        ax.set_ylabel(s)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def expm_check(K: np.ndarray, horizon_s: float = 10.0) -> float:
    """Largest difference between the RK4 constant-reference run and the exact solution via
    the matrix exponential (a check of the integrator)."""
    A, B, _ = _matrices()
    N = feedforward(K)
    Acl = A - B @ K
    b = B @ N @ np.array([0.2, 0.03])
    run = follow(K, "constant", horizon_s)
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = Acl, b
    exact = np.array([la.expm(M * t)[:4, 4] for t in run.t[::100]])
    return float(np.max(np.abs(exact - run.x[::100])))
