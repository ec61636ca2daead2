"""Seed 003 study, re-run (`python -m autopilot compare --plant b747`).

Scenarios:
- table2: the seed's controller comparison (Table 2, Fig.15, Figs 13/14), free response from
  x0 = [1, 0, 0, 0] on the linear model (exact matrix exponential, 0.01 s) with the seed's
  printed pole-placement gain (Eq.44), our python-control `place` gain for the same poles and
  the LQR gain (python-control `lqr`, equal to Eq.49).
- surface-limits: the same free responses on the plant with the surface travel, rate limits
  and servo lag the seed omits (plants/b747/seed.py), fed by the plant's state as
  in the seed (no sensors).
- observers: the observer error e' = (A - L C) e from e(0) = x0 for the seed's Eq.50 and Eq.53
  gains, and the separation-principle loop (xhat(0) = 0, seed §5.8) for each pairing.
- consistent: the dimensionally consistent model (digest §2.6): its poles, what the seed's
  gains do on it, and gains re-designed for it.
- heading-step: the whole vehicle (sensors, estimator, observer, surfaces) in CRUISE turning
  90 deg on MAV_CMD_CONDITION_YAW's target, under each CTRL_TYPE (observer on for PP/LQR), and
  PP/LQR once more as flown before the turn-entry reference model (B7_REF_WN 0, heading gain 0.03).
- mission: the whole vehicle flying missions/b747_cruise_circuit.waypoints in AUTO under each
  CTRL_TYPE (and PP/LQR without the reference model): time, closest approach to each waypoint,
  largest bank and surface use.

Metrics (Table 2 has no definitions; these reproduce it, digest §8 #19): "overshoot" is the
largest negative excursion of a state, or its positive peak if it never goes negative;
settling is the last exit from +-2 % of the state's own largest |x|.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import control as ct
import numpy as np

from autopilot.vehicles.b747 import design
from autopilot.vehicles.b747.vehicle_study import (  # noqa: F401 (the study's API)
    LAWS,
    TRIM_ONLY,
    VEHICLE_RUNS,
    _run_heading,
    _run_mission,
    circuit,
    heading_step,
)
from plants.b747 import seed
from plants.b747.model import B747Lateral
from plants.common.integrators import rk4_step

SCENARIOS: tuple[str, ...] = (
    "table2",
    "surface-limits",
    "observers",
    "consistent",
    "open-loop-step",
    "follower",
    "heading-step",
    "mission",
)
DEFAULT_SCENARIO = "table2"
STATES = ("v", "p", "r", "phi")
UNITS = ("m/s", "rad/s", "rad/s", "rad")
DT_S = 0.01
HORIZON_S = 200.0


@dataclass
class Response:
    """A free response: times, the four lateral states and the surface deflections."""

    label: str
    t: np.ndarray
    x: np.ndarray  # (N, 4)
    u: np.ndarray  # (N, 2) surface deflections (commanded for the linear model)


@dataclass(frozen=True)
class StateMetrics:
    """Table 2's figures for one state (definitions in the module docstring)."""

    overshoot: float
    settling_s: float
    max_abs: float


def matrices(form: str = "published") -> tuple[np.ndarray, np.ndarray]:
    """A and B of the seed's lateral model, "published" or the dimensionally "consistent" one."""
    p = seed.SEED_003 if form == "published" else seed.SEED_003_CONSISTENT
    A, B, _ = seed.lateral_matrices(p)
    return np.array(A), np.array(B)


def seed_design_poles() -> list[complex]:
    """The closed-loop poles the seed places (roll, Dutch roll, spiral)."""
    return design.handling_poles(
        seed.SEED_POLES_ROLL, seed.SEED_POLES_DUTCH_WN, seed.SEED_POLES_DUTCH_ZETA, seed.SEED_POLES_SPIRAL
    )


def gains(A: np.ndarray, B: np.ndarray) -> dict[str, np.ndarray]:
    """The three controller gains of the comparison."""
    return {
        "PP seed Eq.44": np.array(seed.SEED_K_PP),
        "PP place": design.place_gain(A, B, seed_design_poles()),
        "LQR": design.lqr_gain(A, B, np.eye(4), 10.0 * np.eye(2)),
    }


def linear_free_response(A, B, K, x0=seed.SEED_TABLE2_X0, horizon_s=HORIZON_S, dt=DT_S, label="") -> Response:
    """x' = (A - B K) x from x0, sampled exactly every dt; u = -K x."""
    t = np.arange(int(round(horizon_s / dt)) + 1) * dt
    X = free_response(np.asarray(A) - np.asarray(B) @ K, x0, t)
    return Response(label, t, X, -(X @ np.asarray(K).T))


def free_response(F: np.ndarray, x0, t: np.ndarray) -> np.ndarray:
    """x(t) of x' = F x from x0 at the uniform times t, as rows (python-control's
    initial_response: the exact matrix exponential per step)."""
    n = F.shape[0]
    sys = ct.ss(F, np.zeros((n, 1)), np.eye(n), np.zeros((n, 1)))
    return ct.initial_response(sys, t, X0=np.asarray(x0, float)).outputs.T


def limited_free_response(
    K, x0=seed.SEED_TABLE2_X0, horizon_s=HORIZON_S, dt=DT_S, label="", params=seed.SEED_003
) -> Response:
    """u_cmd = -K x on the plant with surface travel, rate and lag; u = actual deflections."""
    plant = B747Lateral(params)
    x = plant.initial_state()
    x[0:4] = list(x0)
    n = int(round(horizon_s / dt)) + 1
    X = np.empty((n, 4))
    U = np.empty((n, 2))
    K = np.asarray(K)
    for k in range(n):
        X[k] = x[0:4]
        U[k] = x[7:9]
        cmd = -(K @ np.asarray(x[0:4]))
        x = plant.constrain(rk4_step(plant.derivatives, k * dt, x, [cmd[0], cmd[1], 0, 0, 0, 0, 0], dt))
    return Response(label, np.arange(n) * dt, X, U)


def state_metrics(t: np.ndarray, s: np.ndarray) -> StateMetrics:
    """Overshoot, 2 % settling time and peak of one state (the module docstring's definitions)."""
    lo = float(s.min())
    over = -lo if lo < 0.0 else float(s.max())
    peak = float(np.abs(s).max())
    out = np.where(np.abs(s) > 0.02 * peak)[0]
    settle = float(t[out[-1] + 1]) if out.size and out[-1] + 1 < len(t) else math.nan
    return StateMetrics(over, settle, peak)


def table2(responses: dict[str, Response]) -> dict[str, dict[str, StateMetrics]]:
    """{law: {state: StateMetrics}} for each response."""
    return {lab: {n: state_metrics(r.t, r.x[:, i]) for i, n in enumerate(STATES)} for lab, r in responses.items()}


def _fmt_table2(m: dict[str, dict[str, StateMetrics]], pp: str, lqr: str) -> str:
    lines = [
        f"{'state':6} {'overshoot PP':>22} {'overshoot LQR':>22} {'settling PP s':>20} {'settling LQR s':>20}",
        f"{'':6} {'seed / ours':>22} {'seed / ours':>22} {'seed / ours':>20} {'seed / ours':>20}",
    ]
    for n in STATES:
        so_pp, so_lqr, ss_pp, ss_lqr = seed.SEED_TABLE2[n]
        a, b = m[pp][n], m[lqr][n]
        lines.append(
            f"{n:6} {so_pp:>11.3f} / {a.overshoot:<8.4f} {so_lqr:>11.3f} / {b.overshoot:<8.4f} "
            f"{ss_pp:>9.0f} / {a.settling_s:<8.1f} {ss_lqr:>9.0f} / {b.settling_s:<8.1f}"
        )
    return "\n".join(lines)


def _fmt_all(m: dict[str, dict[str, StateMetrics]], resp: dict[str, Response]) -> str:
    lines = [f"{'law':16} " + " ".join(f"{n + ' os/ts':>16}" for n in STATES) + f" {'|da|max':>8} {'|dr|max':>8}"]
    for lab, mm in m.items():
        r = resp[lab]
        lines.append(
            f"{lab:16} "
            + " ".join(f"{mm[n].overshoot:>8.4f}/{mm[n].settling_s:<7.1f}" for n in STATES)
            + f" {np.abs(r.u[:, 0]).max():>8.3f} {np.abs(r.u[:, 1]).max():>8.3f}"
        )
    return "\n".join(lines)


def _plot(resp: dict[str, Response], path: str, title: str, horizon_s: float = 130.0) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    for r in resp.values():
        k = r.t <= horizon_s
        for i in range(4):
            axs.flat[i].plot(r.t[k], r.x[k, i], label=r.label)
        axs.flat[4].plot(r.t[k], r.u[k, 0], label=r.label)
        axs.flat[5].plot(r.t[k], r.u[k, 1], label=r.label)
    names = [f"{n} ({u})" for n, u in zip(STATES, UNITS)] + ["aileron (rad)", "rudder (rad)"]
    for ax, n in zip(axs.flat, names):
        ax.set_ylabel(n)
        ax.grid(True)
    axs.flat[0].legend(fontsize=8)
    axs.flat[4].set_xlabel("t (s)")
    axs.flat[5].set_xlabel("t (s)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _run_table2(png_prefix: str) -> None:
    A, B = matrices()
    resp = {lab: linear_free_response(A, B, K, label=lab) for lab, K in gains(A, B).items()}
    m = table2(resp)
    print("Table 2, seed 003 (L617-624) against this re-run: free response from x0 = [1, 0, 0, 0],")
    print("seed's printed PP gain (Eq.44) and LQR (Q = I, R = 10 I):")
    print(_fmt_table2(m, "PP seed Eq.44", "LQR"))
    print("\nAll three gains (overshoot / settling s), and the largest surface deflection asked for (rad):")
    print(_fmt_all(m, resp))
    Kpp = np.array(seed.SEED_K_PP)
    u0 = -Kpp @ np.array(seed.SEED_TABLE2_X0)
    print(
        f"\nSeed PP gain at t = 0: da = {u0[0]:.3f} rad, dr = {u0[1]:.3f} rad "
        f"({math.degrees(u0[1]):.0f} deg of rudder; the seed calls the deflections 'bem pequenas')."
    )
    path = f"{png_prefix}-table2.png"
    _plot(resp, path, "Seed 003 Table 2 / Fig.15: free response from x0 = [1, 0, 0, 0] (linear, no limits)")
    print(f"wrote {path}")


def _run_limits(png_prefix: str) -> None:
    A, B = matrices()
    p = seed.SEED_003
    resp = {}
    for lab, K in gains(A, B).items():
        resp[lab + " lin"] = linear_free_response(A, B, K, label=lab + " (no limits)")
        resp[lab + " lim"] = limited_free_response(K, label=lab + " (limits)")
    m = table2(resp)
    print(
        f"Surface limits (assumed): aileron +-{math.degrees(p.aileron_max_rad):.0f} deg at "
        f"{math.degrees(p.aileron_rate_rads):.0f} deg/s, rudder +-{math.degrees(p.rudder_max_rad):.0f} deg at "
        f"{math.degrees(p.rudder_rate_rads):.0f} deg/s, servo lag {p.servo_tau_s} s."
    )
    print(
        "Free response from x0 = [1, 0, 0, 0] with and without them (overshoot / settling s; "
        "deflections are the surfaces' actual positions with limits):"
    )
    print(_fmt_all(m, resp))
    for lab in gains(A, B):
        r = resp[lab + " lim"]
        sat = np.mean(np.abs(r.u[:, 1]) >= p.rudder_max_rad * 0.999) * HORIZON_S
        print(f"{lab:16} rudder at its stop for {sat:.1f} s")
    path = f"{png_prefix}-surface-limits.png"
    _plot(
        {k: v for k, v in resp.items()}, path, "Surface travel and rate limits: linear vs limited plant", horizon_s=60.0
    )
    print(f"wrote {path}")


def observer_gains(A: np.ndarray) -> dict[str, np.ndarray]:
    """The seed's two observers on y = [v, r]: Eq.50 as printed, and the LQR dual of Eq.51-53."""
    C = design.C_VR
    return {
        "observer PP Eq.50": np.array(seed.SEED_KO_PP),
        "observer LQR Eq.53": design.observer_lqr_gain(A, C, np.diag(seed.SEED_OBS_Q), seed.SEED_OBS_R * np.eye(2)),
    }


def observer_error_responses(x0=seed.SEED_TABLE2_X0) -> dict[str, Response]:
    """Observation error e' = (A - L C) e from e(0) = x0 for both observers (seed §5.7, Fig.16)."""
    A, _B = matrices()
    C = design.C_VR
    return {
        lab: linear_free_response(A - L @ C, np.zeros((4, 2)), np.zeros((2, 4)), x0=np.array(x0), label=lab)
        for lab, L in observer_gains(A).items()
    }


def _run_observers(png_prefix: str) -> None:
    A, B = matrices()
    C = design.C_VR
    obs = observer_gains(A)
    Lpp, Llqr = obs["observer PP Eq.50"], obs["observer LQR Eq.53"]
    x0 = np.array(seed.SEED_TABLE2_X0)
    for lab, L in obs.items():
        eig = np.linalg.eigvals(A - L @ C)
        print(
            f"{lab:20} poles "
            + ", ".join(
                f"{e.real:.5f}{e.imag:+.5f}i" if abs(e.imag) > 1e-9 else f"{e.real:.5f}"
                for e in sorted(eig, key=lambda z: (z.real, z.imag))
            )
        )
    resp = observer_error_responses()
    m = table2(resp)
    print("Observation error from e(0) = [1, 0, 0, 0] (overshoot / settling s):")
    print(_fmt_all(m, resp))
    Ks = gains(A, B)
    print("\nSeparation (seed §5.8): x(0) = [1, 0, 0, 0], xhat(0) = 0; state overshoot / settling s:")
    sep = {}
    for klab in ("PP seed Eq.44", "LQR"):
        K = Ks[klab]
        for olab, L in (("PP obs", Lpp), ("LQR obs", Llqr)):
            Lam = np.block([[A - B @ K, B @ K], [np.zeros((4, 4)), A - L @ C]])
            t = np.arange(int(round(HORIZON_S / DT_S)) + 1) * DT_S
            X = free_response(Lam, np.concatenate([x0, x0]), t)
            xhat = X[:, :4] - X[:, 4:]
            sep[f"{klab} + {olab}"] = Response(f"{klab} + {olab}", t, X[:, :4], -(xhat @ K.T))
    print(_fmt_all(table2(sep), sep))
    path = f"{png_prefix}-observers.png"
    _plot({**resp, **sep}, path, "Observer errors (e(0) = x0) and separation loops (xhat(0) = 0)")
    print(f"wrote {path}")


def _run_consistent(png_prefix: str) -> None:
    Ap, Bp = matrices("published")
    Ac, Bc = matrices("consistent")

    def fmt(e):
        return ", ".join(
            f"{z.real:.4f}{z.imag:+.4f}i" if abs(z.imag) > 1e-9 else f"{z.real:.4f}"
            for z in sorted(np.linalg.eigvals(e), key=lambda z: (z.real, z.imag))
        )

    print("Dimensionally consistent model (A13 = -u0, A14 = g; digest §2.6) against the published one:")
    print(f"  open loop, published : {fmt(Ap)}")
    print(f"  open loop, consistent: {fmt(Ac)}")
    resp = {}
    for lab, K in gains(Ap, Bp).items():
        print(f"  seed-model gain {lab:14} on the consistent plant: {fmt(Ac - Bc @ K)}")
    Kc = {
        "PP place (redesigned)": design.place_gain(Ac, Bc, seed_design_poles()),
        "LQR (redesigned)": design.lqr_gain(Ac, Bc, np.eye(4), 10.0 * np.eye(2)),
    }
    for lab, K in Kc.items():
        print(f"  {lab:23} on the consistent plant: {fmt(Ac - Bc @ K)}")
        resp[lab] = linear_free_response(Ac, Bc, K, label=lab)
    print("Free response of the re-designed loops from x0 = [1, 0, 0, 0] (overshoot / settling s):")
    print(_fmt_all(table2(resp), resp))
    path = f"{png_prefix}-consistent.png"
    _plot(resp, path, "Consistent model, re-designed gains: free response from x0 = [1, 0, 0, 0]", 60.0)
    print(f"wrote {path}")


def run(scenario: str, seed: int = 0, png_prefix: str = "compare") -> int:
    """Print the scenario's metrics and write its PNG ("all" runs every scenario). The linear
    scenarios are noise-free; `seed` seeds the sensors of the whole-vehicle ones."""
    from autopilot.vehicles.b747 import follower_study as fol

    runners = {
        "table2": _run_table2,
        "surface-limits": _run_limits,
        "observers": _run_observers,
        "consistent": _run_consistent,
        "open-loop-step": lambda prefix: print(fol.run_open_loop(prefix)),
        "follower": lambda prefix: print(fol.run_follower(prefix)),
    }
    vehicle_runners = {"heading-step": _run_heading, "mission": _run_mission}
    names = SCENARIOS if scenario == "all" else (scenario,)
    for name in names:
        if name not in runners and name not in vehicle_runners:
            print(f"error: unknown b747 scenario {name!r}; choose from {', '.join(SCENARIOS)} or all", file=sys.stderr)
            return 2
    for name in names:
        if name in runners:
            runners[name](png_prefix)
        else:
            vehicle_runners[name](png_prefix, seed)
        print()
    return 0
