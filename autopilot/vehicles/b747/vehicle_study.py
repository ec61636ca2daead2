"""The 747 study's whole-vehicle scenarios (the heading step in CRUISE and the cruise circuit in
AUTO, under each law), apart from study.py's linear ones; study.py runs and re-exports them."""

from __future__ import annotations

import math

import numpy as np

LAWS = ((0, "PID cascade"), (1, "LQR + observer"), (2, "PP + observer"))
# the same laws as flown before the turn-entry reference model (docs/b747.md): trim only
TRIM_ONLY = {"B7_REF_WN": 0.0, "B7_HDG_GAIN_SF": 0.03}
VEHICLE_RUNS = tuple((c, lab, {}) for c, lab in LAWS) + (
    (1, "LQR, trim only", TRIM_ONLY),
    (2, "PP, trim only", TRIM_ONLY),
)


def _vehicle(ctrl: int, seed: int, extra: dict | None = None):
    from autopilot.sitl.b747 import B747Vehicle

    v = B747Vehicle(seed=seed, extra_params={"CTRL_TYPE": ctrl, "B7_OBSERVER": 1, **(extra or {})})
    v.run_for(1.0)
    return v


def _plot_tracks(runs: dict, path: str, title: str, ylabels: tuple[str, ...]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(ylabels)
    fig, axs = plt.subplots(n, 1, figsize=(10, 2.4 * n), sharex=False)
    for lab, (t, cols) in runs.items():
        for i, ax in enumerate(axs):
            if i == 0 and len(cols) > 4:
                ax.plot(cols[4], cols[5], label=lab)
            else:
                ax.plot(t, cols[i], label=lab)
    for ax, lab in zip(axs, ylabels):
        ax.set_ylabel(lab)
        ax.grid(True)
    axs[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def heading_step(ctrl: int, seed: int, extra: dict | None = None) -> tuple[list, tuple, dict]:
    """One whole-vehicle 90 deg heading change in CRUISE (300 s); returns the samples
    (t, (heading, bank, aileron, rudder) deg) and the metrics of the table."""
    v = _vehicle(ctrl, seed, extra)
    v.stack.yaw_t = math.radians(90.0)
    t, hdg, bank, da, dr, vv = [], [], [], [], [], []
    t0 = v.time_s

    def rec():
        if v.sched.tick % 10 == 0:
            t.append(v.time_s - t0)
            hdg.append(math.degrees(v.x[4]))
            bank.append(math.degrees(v.x[3]))
            da.append(math.degrees(v.x[7]))
            dr.append(math.degrees(v.x[8]))
            vv.append(v.x[0])
        return False

    v.run_until(rec, 300.0)
    h = np.array(hdg)
    tt = np.array(t)
    t90 = float(tt[np.argmax(h >= 81.0)]) if (h >= 81.0).any() else math.nan
    out = np.where(np.abs(h - 90.0) > 2.0)[0]
    settle = float(tt[out[-1] + 1]) if out.size and out[-1] + 1 < len(tt) else math.nan
    m = {
        "t90_s": t90,
        "settle_2deg_s": settle,
        "overshoot_deg": max(0.0, float(h.max()) - 90.0),
        "bank_max_deg": float(np.abs(bank).max()),
        "da_max_deg": float(np.abs(da).max()),
        "dr_max_deg": float(np.abs(dr).max()),
        "v_max_mps": float(np.abs(vv).max()),
    }
    return t, (hdg, bank, da, dr), m


def _run_heading(png_prefix: str, seed: int) -> None:
    print("Whole vehicle, CRUISE, heading target 0 -> 90 deg (sensors, estimator, surfaces; 300 s):")
    print(
        f"{'law':16} {'t90% s':>8} {'settle 2deg s':>14} {'overshoot deg':>14} {'bank max deg':>13} "
        f"{'|da| max':>9} {'|dr| max':>9} {'|v| max':>8}"
    )
    runs = {}
    for ctrl, lab, extra in VEHICLE_RUNS:
        t, cols, m = heading_step(ctrl, seed, extra)
        print(
            f"{lab:16} {m['t90_s']:>8.1f} {m['settle_2deg_s']:>14.1f} {m['overshoot_deg']:>14.2f} "
            f"{m['bank_max_deg']:>13.1f} {m['da_max_deg']:>9.2f} {m['dr_max_deg']:>9.2f} {m['v_max_mps']:>8.3f}"
        )
        runs[lab] = (t, cols)
    path = f"{png_prefix}-heading-step.png"
    _plot_tracks(
        runs,
        path,
        "CRUISE: 90 deg heading change, whole vehicle",
        ("heading (deg)", "bank (deg)", "aileron (deg)", "rudder (deg)"),
    )
    print(f"wrote {path}")


def _circuit_items():
    import os

    from formats.wpl import load_wpl

    path_wpl = os.path.join(os.path.dirname(__file__), "..", "..", "..", "missions", "b747_cruise_circuit.waypoints")
    return load_wpl(path_wpl)


def circuit(ctrl: int, seed: int, extra: dict | None = None) -> tuple[list, tuple, dict]:
    """The cruise circuit in AUTO on the whole vehicle (at most 1200 s); returns the samples
    (t, (north, bank, rudder, rudder, east, north)) and the metrics: time, closest approach to
    each waypoint (wpN_closest_m), largest bank and rudder, and whether the mission completed."""
    from autopilot.frames import geodetic_to_ne

    items = _circuit_items()
    v = _vehicle(ctrl, seed, extra)
    c = v.stack
    for it in items:
        c.validate_item(it)
    c.set_mission(items)
    c.set_mode(10)
    wps = [geodetic_to_ne(v.home[0], v.home[1], it.lat_deg, it.lon_deg) for it in items[1:]]
    best = [math.inf] * len(wps)
    t, n, e, bank, dr = [], [], [], [], []
    t0 = v.time_s

    def rec():
        for j, w in enumerate(wps):
            best[j] = min(best[j], math.hypot(v.x[5] - w[0], v.x[6] - w[1]))
        if v.sched.tick % 50 == 0:
            t.append(v.time_s - t0)
            n.append(v.x[5])
            e.append(v.x[6])
            bank.append(math.degrees(v.x[3]))
            dr.append(math.degrees(v.x[8]))
        return c.auto.done

    done = v.run_until(rec, 1200.0)
    m = {
        "mission_time_s": v.time_s - t0,
        **{f"wp{j + 1}_closest_m": b for j, b in enumerate(best)},
        "bank_max_deg": max(map(abs, bank)),
        "dr_max_deg": max(map(abs, dr)),
        "completed": float(done),
    }
    return t, (n, bank, dr, dr, e, n), m


def _run_mission(png_prefix: str, seed: int) -> None:
    print("Whole vehicle, AUTO, missions/b747_cruise_circuit.waypoints (4 legs, 38.7 km):")
    print(f"{'law':16} {'time s':>7} {'closest approach per waypoint m':>34} {'bank max':>9} {'|dr| max deg':>13}")
    runs = {}
    for ctrl, lab, extra in VEHICLE_RUNS:
        t, cols, m = circuit(ctrl, seed, extra)
        best = [m[k] for k in m if k.endswith("_closest_m")]
        print(
            f"{lab:16} {m['mission_time_s']:>7.0f} {str([round(b) for b in best]):>34} {m['bank_max_deg']:>9.1f} "
            f"{m['dr_max_deg']:>13.2f}"
        )
        runs[lab] = (t, cols)
    path = f"{png_prefix}-mission.png"
    _plot_tracks(
        runs,
        path,
        "AUTO: cruise circuit (top: ground track, east vs north)",
        ("north (m) vs east", "bank (deg)", "rudder (deg)"),
    )
    print(f"wrote {path}")
