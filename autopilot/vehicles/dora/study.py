"""Seed 001's study re-run (§6, digest §8): hover at 10 m in the seed's wind for 600 s with each
observer configuration under the LQR, and the PID cascade, in simulated time.

The loop drives the plant, the seed's sensors and the flight-stack pieces directly (the same
objects the MAVLink vehicle uses): every 0.01 s a compass sample, every 1 s a GPS fix (held in
between), every 0.1 s an altimeter sample; the controller acts on the estimate only.

Metrics per run: the diameter of the ground track (the largest distance between two points of
the true track; the seed's "circle through the extreme points"), over the whole run and after
the wind transients (t >= SETTLED_S), the largest distance from the hover point, and the thrust
used (integral of |T1| + |T2|, and its mean). The wander is split into the estimation error
(estimate minus truth), the control error (estimate minus setpoint) and the GPS error (held fix
minus truth), each as a diameter."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from autopilot.vehicles.dora.design import DoraDesign, DoraGains, design, linear_model
from autopilot.vehicles.dora.estimation import DoraEstimator
from autopilot.vehicles.dora.laws import AltitudeHold, CascadeGains, LqrLaw, PidCascade, Reference, Weathervane
from plants.common.integrators import rk4_step
from plants.dora.model import HOVER_POINT, SEED_OPERATING_POINT, Dora, SeedWind
from plants.dora.seed import HOVER_ALT_M, SEED_001, DoraParams
from plants.dora.sensors import DoraAltimeter, DoraCompass, DoraGps

DT_S = 0.01
SETTLED_S = 90.0  # "after the initial wind condition": both wind changes are over by 35 s
SEED_DIAMETERS_M = {1: 145.0, 2: 7.7, 3: 5.4}  # seed §6 L303-L305
SEED_SETTLED_M = {3: 3.3}  # seed §6 L305
ACCEPT_M = 10.0  # seed §6 L303


@dataclass
class HoverRun:
    label: str
    t: list = field(default_factory=list)
    x: list = field(default_factory=list)
    y: list = field(default_factory=list)
    xe: list = field(default_factory=list)
    ye: list = field(default_factory=list)
    gx: list = field(default_factory=list)  # the held GPS fix
    gy: list = field(default_factory=list)
    hold_xy: tuple = (0.0, 0.0)  # the setpoint
    psi: list = field(default_factory=list)
    est6: list = field(default_factory=list)  # the estimate (x, y, psi, u, v, r), Fig. 4's blue
    true6: list = field(default_factory=list)  # the true state, Fig. 4's red
    psi_meas: list = field(default_factory=list)  # the compass sample
    h: list = field(default_factory=list)
    thrust_ns: float = 0.0
    seconds: float = 0.0


def track_diameter(x, y) -> float:
    """Largest distance between two points of the track (via the convex hull)."""
    pts = np.column_stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)])
    if len(pts) < 2:
        return 0.0
    try:
        from scipy.spatial import ConvexHull

        pts = pts[ConvexHull(pts).vertices]
    except Exception:  # degenerate (collinear) tracks: use every point
        pass
    d = pts[:, None, :] - pts[None, :, :]
    return float(np.sqrt((d**2).sum(-1)).max())


def build_design(
    gains: DoraGains = DoraGains(), params: DoraParams = SEED_001, design_airspeed_mps: float | None = 3.0
) -> DoraDesign:
    """Gains from the headwind hover point (default) or, with design_airspeed_mps=None, from
    the seed's literal still-air point u = v = 3 m/s."""
    plant = Dora(params)
    if design_airspeed_mps is None:
        return design(linear_model(plant.horizontal_derivatives, SEED_OPERATING_POINT), gains)
    return design(linear_model(plant.headwind_model(design_airspeed_mps), HOVER_POINT), gains)


def simulate(
    config: int,
    ctrl: str = "lqr",
    seconds: float = 600.0,
    seed: int = 1,
    wind=SeedWind(),
    d: DoraDesign | None = None,
    params: DoraParams = SEED_001,
    record_every: int = 10,
    gps_sigma_m: float | None = None,
    compass_sigma_rad: float | None = None,
    feedforward: bool = True,
    wvane_tau_s: float = 10.0,
    truth_feedback: bool = False,
    gps_white: bool = False,
    gps_tau_scale: float = 1.0,
) -> HoverRun:
    """Hover at 10 m where the first fix says the ship is; config = observer configuration 1-3,
    ctrl 'lqr' or 'pid'. For diagnosis only: gps_sigma_m / compass_sigma_rad override the noise,
    truth_feedback flies on truth, feedforward=False drops the force cancellation,
    wvane_tau_s=0 holds the heading, gps_white / gps_tau_scale change the GPS error model."""
    d = d or build_design(params=params)
    plant = Dora(params)
    ss = np.random.SeedSequence(seed)
    r_gps, r_cmp, r_alt = (np.random.default_rng(s) for s in ss.spawn(3))
    gps = DoraGps(r_gps, white=gps_white, tau_scale=gps_tau_scale)
    compass, alt = DoraCompass(r_cmp), DoraAltimeter(r_alt)
    if gps_sigma_m is not None:
        gps.scale = gps_sigma_m / gps.sigma_m
    if compass_sigma_rad is not None:
        compass.sigma_rad = compass_sigma_rad
    est = DoraEstimator(d, config)
    law = LqrLaw(
        d.K, params.thrust_min_n, params.thrust_max_n, B_ff=d.B_ff if (feedforward and d.gains.disturbance) else None
    )
    pid = PidCascade(CascadeGains(), params.d12_m / 2, params.thrust_min_n, params.thrust_max_n)
    hold = AltitudeHold(params.t3_max_n)
    x = plant.initial_state(h_m=HOVER_ALT_M)
    n_steps = int(round(seconds / DT_S))
    gps_every = int(round(gps.period_s / DT_S))
    alt_every = int(round(alt.period_s / DT_S))
    run = HoverRun(f"{DoraEstimator.NAMES[config]} + {ctrl.upper()}")
    fix = gps.sample(x[0], x[1])
    est.reset(fix[0], fix[1], compass.sample(x[2]))
    hold_xy = (x[0], x[1]) if truth_feedback else (fix[0], fix[1])  # hold where we are, as LOITER
    run.hold_xy = (float(hold_xy[0]), float(hold_xy[1]))
    vane = Weathervane(wvane_tau_s)
    vane.reset(est.state()[2])
    t3 = 0.0
    wall = time.perf_counter()
    for k in range(n_steps):
        t = k * DT_S
        if k % gps_every == 0 and k:
            fix = gps.sample(x[0], x[1])
        if k % alt_every == 0:
            hold.measure(alt.sample(x[6]), alt.period_s)
            t3 = hold.update(HOVER_ALT_M, alt.period_s)
        psi_m = compass.sample(x[2])
        e = tuple(x[:6]) if truth_feedback else est.state()
        ref = Reference(hold_xy[0], hold_xy[1], vane.update(e[2], DT_S))
        if ctrl == "lqr":
            t1, t2 = law.update(e, ref, est.disturbance)
        else:
            t1, t2 = pid.update(e, ref, DT_S)
        est.update(fix, psi_m, (t1, t2), ref.psi_rad)
        wn, we = wind(t)
        x = rk4_step(plant.derivatives, t, x, [t1, t2, t3, wn, we], DT_S)
        run.thrust_ns += (abs(t1) + abs(t2)) * DT_S
        if k % record_every == 0:
            run.t.append(t + DT_S)
            run.x.append(x[0])
            run.y.append(x[1])
            run.xe.append(e[0])
            run.ye.append(e[1])
            run.gx.append(fix[0])
            run.gy.append(fix[1])
            run.psi.append(x[2])
            run.est6.append(tuple(e))
            run.true6.append(tuple(x[:6]))
            run.psi_meas.append(psi_m)
            run.h.append(x[6])
    run.seconds = time.perf_counter() - wall
    return run


@dataclass(frozen=True)
class HoverMetrics:
    diameter_m: float
    settled_diameter_m: float
    max_dist_m: float
    thrust_ns: float
    mean_thrust_n: float
    h_err_max_m: float
    # where the wander comes from: truth - setpoint = (estimate - setpoint) - (estimate - truth)
    est_err_diameter_m: float  # D of estimate minus truth (estimation error)
    ctrl_diameter_m: float  # D of estimate minus setpoint (control error)
    gps_err_diameter_m: float  # D of the held fix minus truth (the GPS error itself)


def metrics(run: HoverRun, settled_s: float = SETTLED_S) -> HoverMetrics:
    t = np.asarray(run.t)
    x, y = np.asarray(run.x), np.asarray(run.y)
    xe, ye, gx, gy = (np.asarray(v) for v in (run.xe, run.ye, run.gx, run.gy))
    late = t >= settled_s
    dur = t[-1] if len(t) else 0.0
    return HoverMetrics(
        track_diameter(x, y),
        track_diameter(x[late], y[late]) if late.sum() > 1 else math.nan,
        float(np.hypot(x, y).max()),
        run.thrust_ns,
        run.thrust_ns / dur if dur else math.nan,
        float(np.abs(np.asarray(run.h) - HOVER_ALT_M).max()),
        track_diameter(xe - x, ye - y),
        track_diameter(xe - run.hold_xy[0], ye - run.hold_xy[1]),
        track_diameter(gx - x, gy - y),
    )


def fig4(run: HoverRun, settled_s: float = SETTLED_S) -> dict[str, dict[str, float]]:
    """Seed Fig. 4 in numbers (true states against the estimates, after settled_s): per state
    the mean (bias) and standard deviation of estimate minus truth, and for x, y, psi the same
    for the measurement (held GPS fix, compass); `*_step` is the RMS change between records
    (0.1 s), how smooth the estimate and the measurement read."""

    def wrap(a):
        return (a + math.pi) % (2 * math.pi) - math.pi

    late = np.asarray(run.t) >= settled_s
    est, tru = np.asarray(run.est6)[late], np.asarray(run.true6)[late]
    meas = {0: np.asarray(run.gx)[late], 1: np.asarray(run.gy)[late], 2: np.asarray(run.psi_meas)[late]}
    out = {}
    for i, name in enumerate(("x", "y", "psi", "u", "v", "r")):
        err = est[:, i] - tru[:, i]
        err = wrap(err) if i == 2 else err
        row = {"est_bias": float(err.mean()), "est_std": float(err.std())}
        row["est_step"] = float(np.sqrt(np.mean(np.diff(est[:, i]) ** 2)))
        if i in meas:
            m = meas[i] - tru[:, i]
            m = wrap(m) if i == 2 else m
            row.update(meas_bias=float(m.mean()), meas_std=float(m.std()))
            row["meas_step"] = float(np.sqrt(np.mean(np.diff(meas[i]) ** 2)))
        out[name] = row
    return out


SCENARIOS = ("wind-hover", "wind-hover-60s", "seed-observers", "seed-point", "still-air")
# what each scenario changes: run length, wind, design
_SCENARIO_DOC = {
    "wind-hover": "the seed's 600 s wind, our design",
    "wind-hover-60s": "the first 60 s of it",
    "seed-observers": "600 s wind; observers without the force states (the seed's six-state observers)",
    "seed-point": "600 s wind; LQR and observers designed at the seed's still-air point u = v = 3 m/s",
    "still-air": "600 s without wind",
}
DEFAULT_SCENARIO = "seed-observers"  # the seed's own six-state observers (issue 17)
CASES = ((1, "lqr"), (2, "lqr"), (3, "lqr"), (3, "pid"))


class _Still:
    def __call__(self, t_s: float) -> tuple[float, float]:
        return 0.0, 0.0


def _plot(runs, png: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 4.4))
    for ax, (run, m) in zip(np.atleast_1d(axes), runs):
        ax.plot(run.y, run.x, lw=0.8, label="truth")
        ax.plot(0.0, 0.0, "k+", ms=10)
        circ = np.linspace(0, 2 * np.pi, 100)
        ax.plot(5.0 * np.sin(circ), 5.0 * np.cos(circ), "g--", lw=0.7, label="10 m circle")
        ax.set_title(
            f"{run.label}\nD = {m.diameter_m:.1f} m (after {SETTLED_S:.0f} s {m.settled_diameter_m:.1f} m)", fontsize=8
        )
        ax.set_xlabel("east (m)")
        ax.set_ylabel("north (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def run(scenario: str, seed: int, png_prefix: str) -> int:
    if scenario not in SCENARIOS:
        print(f"unknown scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}", file=sys.stderr)
        return 2
    seconds = 60.0 if scenario == "wind-hover-60s" else 600.0
    wind = _Still() if scenario == "still-air" else SeedWind()
    if scenario == "seed-observers":
        d = build_design(DoraGains(disturbance=False))
    elif scenario == "seed-point":
        d = build_design(design_airspeed_mps=None)
    else:
        d = build_design()
    print(f"scenario {scenario}: {_SCENARIO_DOC[scenario]}")
    print(
        f"DORA hover at {HOVER_ALT_M:.0f} m, {seconds:.0f} s, scenario {scenario}, seed {seed}; "
        f"LQR Q = {d.gains.q_lqr}, R = {d.gains.r_lqr} I; rank(ctrb) = {d.ctrb_rank}"
    )
    print(
        f"{'config':<34} {'D (m)':>8} {'D late':>8} {'max r':>7} {'thrust N s':>11} {'mean N':>7} "
        f"{'seed D':>7} {'D est-tru':>9} {'D est-set':>9} {'D gps err':>9} {'wall s':>7}"
    )
    out = []
    for config, ctrl in CASES:
        r = simulate(config, ctrl, seconds, seed, wind, d)
        m = metrics(r)
        seed_d = SEED_DIAMETERS_M.get(config) if ctrl == "lqr" else None
        print(
            f"{str(config) + ' ' + r.label:<34} {m.diameter_m:8.2f} {m.settled_diameter_m:8.2f} "
            f"{m.max_dist_m:7.2f} {m.thrust_ns:11.0f} {m.mean_thrust_n:7.2f} "
            f"{(f'{seed_d:.1f}' if seed_d else '-'):>7} {m.est_err_diameter_m:9.2f} {m.ctrl_diameter_m:9.2f} "
            f"{m.gps_err_diameter_m:9.2f} {r.seconds:7.1f}"
        )
        out.append((r, m))
    png = f"{png_prefix}-{scenario}.png"
    _plot(out, png, f"DORA seed 001 hover, scenario {scenario}, seed {seed}")
    print(f"wrote {png}")
    return 0
