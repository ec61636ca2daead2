"""The seed 000 study re-run (seed §3.3, §4; digest §7, §8): altitude ramps 0 -> 10 m at 0.5 and
1 m/s and 2 m/s gusts from t = 5 s to 10 s along body X, body Z and oblique, each under the
seed's PID pair and its LQR, in the seed's setting: ideal sensors (seed assumption 2, App. A.1),
free air (no ground), start at the V = 6 m/s trim, vectoring held at trim. Our additions, the
assumed actuator limits and rates, are on (plants/airship/seed.py); the plant is
integrated by RK4 at 100 Hz and the laws run at 50 Hz.

Gusts are the air's velocity (+X is a tailwind, +Z a downdraft), rectangular, on the
aerodynamics only (digest §10 item 16 leaves shape, sign and entry open). The seed's
"significant altitude increase" after the body-X gust is not reproduced under any entry:
`gust_x_finding` measures why, and `run` prints it with the gust-x table.

Metrics (altitude h, truth): `reach_s` first time at the reference's final value (ramps) ·
`over_m` overshoot above it · `settle_s` last entry into +-BAND_M around the final value ·
`equil_s` last entry into the new equilibrium (h within BAND_M and u, theta, q within
EQ_U_MPS, EQ_ANG_DEG, EQ_ANG_DEG/s of trim: the seed's "atinge o novo equilíbrio"; seed setting
only) · `dh_max_m` largest |h - h_ref| after the ramp or during/after a gust · `iae_m_s` integral of
|h - h_ref| · `T_min/T_max` thrust per motor · `de_pk` largest |elevator - trim| (deg) ·
`sat_s` time with an actuator at a limit."""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
from dataclasses import dataclass, field

import numpy as np

from autopilot.sitl.airship_model import seed_trim
from autopilot.vehicles.airship.laws import (
    SEED_LQR_R_TEXT,
    ActuatorLimits,
    LongState,
    LongTarget,
    SeedLqrLaw,
    SeedPidLaw,
    TrimPoint,
)
from plants.airship.model import Airship, AirshipActuators
from plants.airship.seed import SEED_000, AirshipParams
from plants.common.integrators import rk4_step

SEED_SCENARIOS = ("ramp-gentle", "ramp-steep", "gust-x", "gust-z", "gust-xz")
VEHICLE_PREFIX = "vehicle-"
SCENARIOS = (*SEED_SCENARIOS, *(VEHICLE_PREFIX + n for n in SEED_SCENARIOS), "all", "vehicle-all")
DEFAULT_SCENARIO = "all"
RAMPS = {"ramp-gentle": 0.5, "ramp-steep": 1.0}  # m/s, seed §3.3
_G = 2.0 / math.sqrt(2.0)
GUSTS = {"gust-x": (2.0, 0.0), "gust-z": (0.0, 2.0), "gust-xz": (_G, _G)}  # body X, Z (m/s)
GUST_START_S, GUST_END_S = 5.0, 10.0  # seed §3.3
CLIMB_M = 10.0
DURATION_S = 100.0
PHYS_DT = 0.01
CTRL_DIV = 2
BAND_M = 0.2  # 2 % of the 10 m climb
EQ_U_MPS, EQ_ANG_DEG = 0.1, 0.5  # "at the new equilibrium": u, theta, q bands
# PID: the seed's pair; LQR: the seed's LQR keeping station with a point moving on the trim
# trajectory (our reading of its x_e weight); LQRs: the same gains as a pure speed hold (no x_e
# feedback). autopilot/vehicles/airship/laws.py says why both.
LAWS = ("PID", "LQR", "LQRs")


@dataclass
class Run:
    law: str
    scenario: str
    t: list = field(default_factory=list)
    x: list = field(default_factory=list)  # plant states
    cmd: list = field(default_factory=list)  # applied thrust, mu, elevator
    href: list = field(default_factory=list)


def reference_alt(scenario: str, t_s: float) -> tuple[float, float]:
    """(h_ref m, h_ref rate m/s) at t_s."""
    rate = RAMPS.get(scenario)
    if rate is None:
        return 0.0, 0.0
    return min(CLIMB_M, rate * t_s), (rate if rate * t_s < CLIMB_M else 0.0)


def gust_at(scenario: str, t_s: float) -> tuple[float, float]:
    g = GUSTS.get(scenario)
    return g if g is not None and GUST_START_S <= t_s < GUST_END_S else (0.0, 0.0)


def make_law(
    law: str, params: AirshipParams = SEED_000, R=SEED_LQR_R_TEXT, pid_sign: float = 1.0, thrust_min_n: float = 0.0
):
    tr = seed_trim(params)
    point = TrimPoint(tr.x, tr.thrust_n, tr.mu_deg, tr.elevator_deg)
    limits = ActuatorLimits(thrust_min_n, params.thrust_max_n, params.elevator_max_deg)
    if law == "PID":
        return SeedPidLaw(point, limits, elevator_sign=pid_sign), tr
    if law in ("LQR", "LQRs"):
        return SeedLqrLaw(
            tr.sys, point, limits, PHYS_DT * CTRL_DIV, R=R, xe_mode=1 if law == "LQR" else 0, xe_err_max_m=math.inf
        ), tr
    raise ValueError(f"unknown law {law!r}; one of {', '.join(LAWS)}")


# How a gust could enter the seed's equations, which have no wind at all (App. D `xdot_long.m`;
# the Simulink wiring is unpublished, digest §10 item 16). "aero" is our plant's model; the
# others are the readings the seed's silence leaves open, used only by gust_x_finding.
GUST_ENTRIES = {
    "aero": "air velocity along +X/+Z (tailwind/downdraft) in the aerodynamics only (ours)",
    "aero-headwind": "the same with the opposite sign (headwind/updraft)",
    "kinematic": "the air carries the body: added to x_e_dot and h_dot, aerodynamics unchanged",
    "state": "added to u, w before the whole model (aerodynamics, inertial terms, kinematics)",
    "force": "the gust's value read as a force in N along body X/Z (a step into the force sum), "
    "through the mass matrix with added masses",
}


def gust_derivatives(plant: Airship, entry: str):
    """plant.derivatives with the gust inputs (u[5], u[6]) entered as GUST_ENTRIES[entry] says."""
    if entry == "aero":
        return plant.derivatives
    if entry not in GUST_ENTRIES:
        raise ValueError(f"unknown gust entry {entry!r}; one of {', '.join(GUST_ENTRIES)}")

    def f(t_s, x, u):
        gu, gw = u[5], u[6]
        if entry == "aero-headwind":
            return plant.derivatives(t_s, x, [*u[:5], -gu, -gw])
        calm = [*u[:5], 0.0, 0.0]
        if entry == "state":
            return plant.derivatives(t_s, [x[0] + gu, x[1] + gw, *x[2:]], calm)
        d = plant.derivatives(t_s, x, calm)
        if entry == "force":
            mi = plant._minv
            d[0] += mi[0][0] * gu + mi[0][1] * gw
            d[1] += mi[1][0] * gu + mi[1][1] * gw
            d[3] += mi[2][0] * gu + mi[2][1] * gw
            return d
        sth, cth = math.sin(x[2]), math.cos(x[2])
        d[4] += gu * cth + gw * sth
        d[5] += gu * sth - gw * cth
        return d

    return f


def simulate(
    scenario: str,
    law: str,
    params: AirshipParams = SEED_000,
    duration_s: float = DURATION_S,
    R=SEED_LQR_R_TEXT,
    pid_sign: float = 1.0,
    gust_entry: str = "aero",
    thrust_min_n: float = 0.0,
) -> Run:
    """One closed-loop run in simulated time; deterministic (no noise in the seed's setting).
    `thrust_min_n` below 0 lets the propeller push backwards (the seed has no limits at all)."""
    if scenario not in RAMPS and scenario not in GUSTS:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {', '.join(SEED_SCENARIOS)}")
    ctrl, tr = make_law(law, params, R, pid_sign, thrust_min_n)
    plant = Airship(params)
    deriv = gust_derivatives(plant, gust_entry)
    act = AirshipActuators(params, tr.u)
    act.lo = (thrust_min_n, *act.lo[1:])
    x = list(tr.x)
    u = [*tr.u, 0.0, 0.0, 0.0, 0.0]
    cmd = tr.u
    run = Run(law, scenario)
    dtc = PHYS_DT * CTRL_DIV
    for k in range(int(round(duration_s / PHYS_DT))):
        t = k * PHYS_DT
        if k % CTRL_DIV == 0:
            href, climb = reference_alt(scenario, t)
            c = ctrl.update(LongState(*x), LongTarget(tr.x[0], href, climb), tr.mu_deg, dtc)
            cmd = (c.thrust_n, c.mu_deg, c.elevator_deg)
            run.t.append(t)
            run.x.append(list(x))
            run.cmd.append(list(u[:3]))
            run.href.append(href)
        u[0:3] = act.step(cmd, PHYS_DT)
        u[5:7] = gust_at(scenario, t)
        x = rk4_step(deriv, t, x, u, PHYS_DT)  # free air: no ground clamp
    return run


VEHICLE_BASE_ALT_M = 20.0


def simulate_vehicle(
    scenario: str, law: str, seed: int = 0, duration_s: float = DURATION_S, params: dict | None = None
) -> Run:
    """The same test on the whole vehicle (sensors with noise, estimator, flight stack, LOITER),
    in simulated time: cruising at VEHICLE_BASE_ALT_M, the ramp streamed as gcs_tools
    altitude-ramp streams it (10 Hz targets with a climb feed-forward), the gust triggered by
    SIM_GUST_* parameters. h is recorded relative to the base altitude; LQRs sets LQR_XE_MODE 0.
    `params` are set at start (what a campaign varies: SIM_WIND_SPD, a gain, ...)."""
    from autopilot.sitl.airship import AirshipVehicle
    from autopilot.vehicles.airship import modes as am

    base = scenario[len(VEHICLE_PREFIX) :]
    if base not in RAMPS and base not in GUSTS:
        raise ValueError(f"unknown scenario {scenario!r}")
    # ASHIP_ALT_ACC 0: the streamed ramp reaches the laws raw, as in the seed's test
    extra = {
        "ASHIP_ALT_ACC": 0.0,
        **(params or {}),
        "CTRL_TYPE": 0 if law == "PID" else 1,
        "LQR_XE_MODE": 0 if law == "LQRs" else 1,
    }
    v = AirshipVehicle(seed=seed, extra_params=extra)
    c = v.stack
    if not v.run_until(lambda: c.est.position_ok, 30.0):
        raise RuntimeError("the estimator never got a position")
    c.set_mode(am.LOITER)
    c.arm()
    c.takeoff(VEHICLE_BASE_ALT_M)
    v.run_for(VEHICLE_BASE_ALT_M / v.params["ASHIP_CLIMB"] + 40.0)
    c.active_law.reset()  # the run starts from a settled cruise, fresh law
    run = Run(law, scenario)
    home_d = c.home_ned()[2]
    if base in GUSTS:
        gx, gz = GUSTS[base]
        for name, val in (("SIM_GUST_X", gx), ("SIM_GUST_Z", gz), ("SIM_GUST_DUR", GUST_END_S - GUST_START_S)):
            if name not in (params or {}):  # a campaign's own gust wins
                v.params.set(name, val, save=False)
    t0 = v.sched.time_us
    steps = int(round(duration_s / 0.02))
    for k in range(steps):
        t = (v.sched.time_us - t0) * 1e-6
        href, climb = reference_alt(base, t)
        if k % 5 == 0 and base in RAMPS:
            c.guided_position(0.0, 0.0, home_d - (VEHICLE_BASE_ALT_M + href), vel_ff_ned=(0.0, 0.0, -climb))
        if base in GUSTS and k == int(round(GUST_START_S / 0.02)):
            v.params.set("SIM_GUST_START", 1, save=False)
        x = list(v.x)
        x[5] -= VEHICLE_BASE_ALT_M
        run.t.append(t)
        run.x.append(x)
        run.cmd.append(list(v.u[:3]))
        run.href.append(href)
        v.run_for(0.02)
    return run


OPEN_LOOP_S = 60.0


def open_loop_gust(
    gust: tuple[float, float], params: AirshipParams = SEED_000, entry: str = "aero", duration_s: float = OPEN_LOOP_S
) -> float:
    """Largest |h - h_trim| (m) with thrust, vectoring and elevator held at trim (no controller)
    under the seed's 5 s gust."""
    tr = seed_trim(params)
    f = gust_derivatives(Airship(params), entry)
    x, u, peak = list(tr.x), [*tr.u, 0.0, 0.0, 0.0, 0.0], 0.0
    for k in range(int(round(duration_s / PHYS_DT))):
        t = k * PHYS_DT
        u[5:7] = gust if GUST_START_S <= t < GUST_END_S else (0.0, 0.0)
        x = rk4_step(f, t, x, u, PHYS_DT)
        peak = max(peak, abs(x[5]))
    return peak


@functools.lru_cache(maxsize=4)
def gust_x_finding(
    params: AirshipParams = SEED_000, entries=tuple(GUST_ENTRIES), laws=("PID", "LQR"), duration_s: float = 60.0
) -> dict:
    """Why the seed's "significant altitude increase" after the body-X gust (seed §4, L614)
    cannot come from its own equations: (1) at trim an air velocity along X enters the vertical
    and pitch equations about 20x and 175x more weakly than one along Z (the gust columns are
    minus the aerodynamic part of eq. (3.1)'s u and w columns, A(2,1) = 0.0063, A(4,1) = 0.0080
    against A(2,2) = -0.1298, A(4,2) = -1.4074); (2) with no controller at all the 2 m/s 5 s
    gust moves h by decimetres along X and by metres along Z; (3) closed loop, under every gust
    entry of GUST_ENTRIES, the body-X gust never takes h out of the +-BAND_M band."""
    tr = seed_trim(params)
    plant = Airship(params)
    x0, u0, eps = list(tr.x), [*tr.u, 0.0, 0.0, 0.0, 0.0], 1e-4

    def column(i):
        up, dn = list(u0), list(u0)
        up[i] += eps
        dn[i] -= eps
        return [(a - b) / (2 * eps) for a, b in zip(plant.derivatives(0.0, x0, up), plant.derivatives(0.0, x0, dn))]

    cx, cz = column(5), column(6)
    unlimited = unlimited_params(params)
    z_run = simulate("gust-z", "LQR", unlimited)
    z_free, z_h = metrics(z_run, unlimited), [s[5] for s in z_run.x]
    z_peak = max(z_h, key=abs)
    closed = {}
    for entry in entries:
        for law in laws:
            m = metrics(simulate("gust-x", law, params, duration_s, gust_entry=entry), params)
            closed[(entry, law)] = (m["dh_max_m"], m["settle_s"])
    return {
        "col_x": cx,
        "col_z": cz,
        "open_x": open_loop_gust(GUSTS["gust-x"], params),
        "open_mx": open_loop_gust((-2.0, 0.0), params),
        "open_z": open_loop_gust(GUSTS["gust-z"], params),
        "closed": closed,
        "z_free_lqr": (z_peak, z_free["settle_s"]),
    }


def unlimited_params(params: AirshipParams = SEED_000) -> AirshipParams:
    """The seed's setting: none of the project's thrust and elevator limits or rates."""
    return dataclasses.replace(
        params, thrust_max_n=1e6, thrust_rate_nps=1e9, elevator_max_deg=1e3, elevator_rate_dps=1e9
    )


def forty_second_figure(params: AirshipParams = SEED_000) -> dict[str, dict[str, float]]:
    """The seed's one timing (gentle ramp: the LQR reaches the new equilibrium about 40 s after
    the PID first reaches 10 m), with the project's actuator limits and without them (the seed
    has none). Per case: PID reach, LQR equilibrium and altitude-settling delays after it, and
    the LQR's seconds on a limit."""
    out = {}
    for case, p, tmin in (("limited", params, 0.0), ("unlimited", unlimited_params(params), -1e6)):
        pid = metrics(simulate("ramp-gentle", "PID", p, thrust_min_n=tmin), p)
        lqr = metrics(simulate("ramp-gentle", "LQR", p, thrust_min_n=tmin), p)
        out[case] = {
            "pid_reach_s": pid["reach_s"],
            "lqr_equil_after_s": lqr["equil_s"] - pid["reach_s"],
            "lqr_settle_after_s": lqr["settle_s"] - pid["reach_s"],
            "lqr_sat_s": lqr["sat_s"],
            "lqr_T_max": lqr["T_max"],
            "lqr_T_min": lqr["T_min"],
        }
    return out


def finding_lines(f: dict) -> list[str]:
    cx, cz = f["col_x"], f["col_z"]
    lines = [
        "gust-x finding (seed §4: 'aumento de altitude expressivo', settling in about 50 s): "
        "not from the seed's equations",
        f"  at trim, per m/s of air velocity: w_dot {cx[1]:+.4f} (X) vs {cz[1]:+.4f} (Z) 1/s, "
        f"q_dot {cx[3]:+.4f} (X) vs {cz[3]:+.4f} (Z) rad/s^2 per m/s (= -A(:,1), -A(:,2) of eq. 3.1)",
        f"  open loop (controls held at trim), 2 m/s for 5 s: max|dh| {f['open_x']:.3f} m (+X tailwind), "
        f"{f['open_mx']:.3f} m (-X headwind), {f['open_z']:.3f} m (+Z)",
    ]
    for (entry, law), (dh, settle) in f["closed"].items():
        lines.append(
            f"  closed loop gust-x, entry {entry:13} {law:4}: max|dh| {dh:.3f} m, "
            f"{'never leaves' if settle == 0.0 else f'back inside at {settle:.1f} s of'} "
            f"the +-{BAND_M:g} m band"
        )
    dz, sz = f["z_free_lqr"]
    lines.append(
        f"  what the seed's sentence does fit: gust-z, LQR, no actuator limits (the seed has none): "
        f"peak dh {dz:+.3f} m, back inside the band at {sz:.1f} s"
    )
    return lines


def metrics(run: Run, params: AirshipParams = SEED_000) -> dict[str, float]:
    t = np.asarray(run.t)
    h = np.asarray([s[5] for s in run.x])
    href = np.asarray(run.href)
    cmd = np.asarray(run.cmd)
    dt = t[1] - t[0]
    scen = run.scenario[len(VEHICLE_PREFIX) :] if run.scenario.startswith(VEHICLE_PREFIX) else run.scenario
    final = CLIMB_M if scen in RAMPS else 0.0
    err = h - href
    reach = float(t[np.argmax(h >= final)]) if scen in RAMPS and np.any(h >= final) else math.nan
    outside = np.where(np.abs(h - final) > BAND_M)[0]
    if outside.size == 0:
        settle = 0.0
    elif outside[-1] + 1 >= len(t):
        settle = math.nan
    else:
        settle = float(t[outside[-1] + 1])
    tr = seed_trim(params)
    tr_de = tr.elevator_deg
    xs = np.asarray(run.x)
    off = (
        (np.abs(h - final) > BAND_M)
        | (np.abs(xs[:, 0] - tr.x[0]) > EQ_U_MPS)
        | (np.abs(np.degrees(xs[:, 2] - tr.x[2])) > EQ_ANG_DEG)
        | (np.abs(np.degrees(xs[:, 3])) > EQ_ANG_DEG)
    )
    idx = np.where(off)[0]
    equil = 0.0 if idx.size == 0 else (math.nan if idx[-1] + 1 >= len(t) else float(t[idx[-1] + 1]))
    if run.scenario.startswith(VEHICLE_PREFIX):
        equil = math.nan  # under sensor noise the LQR's u wanders +-0.5 m/s (no integrator)
    lo = (0.0, -params.elevator_max_deg)
    hi = (params.thrust_max_n, params.elevator_max_deg)
    sat = np.any(np.isclose(cmd[:, [0, 2]], lo, atol=1e-6) | np.isclose(cmd[:, [0, 2]], hi, atol=1e-6), axis=1)
    after = t >= (CLIMB_M / RAMPS[scen] if scen in RAMPS else GUST_START_S)
    return {
        "reach_s": reach,
        "over_m": float(max(0.0, h.max() - final)) if scen in RAMPS else math.nan,
        "settle_s": settle,
        "equil_s": equil,
        "dh_max_m": float(np.max(np.abs(err[after]))),
        "iae_m_s": float(np.sum(np.abs(err)) * dt),
        "T_min": float(cmd[:, 0].min()),
        "T_max": float(cmd[:, 0].max()),
        "de_pk": float(np.max(np.abs(cmd[:, 2] - tr_de))),
        "sat_s": float(np.sum(sat) * dt),
    }


COLS = ("reach_s", "over_m", "settle_s", "equil_s", "dh_max_m", "iae_m_s", "T_min", "T_max", "de_pk", "sat_s")


def table(rows: list[tuple[Run, dict]]) -> str:
    head = f"{'scenario':20} {'law':4} " + " ".join(f"{c:>9}" for c in COLS)
    lines = [head, "-" * len(head)]
    for run, m in rows:
        lines.append(f"{run.scenario:20} {run.law:4} " + " ".join(f"{m[c]:9.3f}" for c in COLS))
    by = {(r.scenario, r.law): m for r, m in rows}
    for sc in (*RAMPS, *(VEHICLE_PREFIX + r for r in RAMPS)):
        for law in ("LQR", "LQRs"):
            if (sc, "PID") in by and (sc, law) in by:
                r = by[(sc, "PID")]["reach_s"]
                eq = by[(sc, law)]["equil_s"]
                lines.append(
                    f"{sc}: {law} altitude settles {by[(sc, law)]['settle_s'] - r:.1f} s"
                    + ("" if math.isnan(eq) else f" and reaches the equilibrium {eq - r:.1f} s")
                    + f" after the PID first reaches {CLIMB_M:g} m (seed §4, gentle ramp: about 40 s)"
                )
    return "\n".join(lines)


COLOURS = {"PID": "tab:orange", "LQR": "tab:blue", "LQRs": "tab:green"}  # the seed's orange and blue


def plot(scenario: str, runs: list[Run], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = (
        ("h (m)", lambda r: [s[5] for s in r.x]),
        ("u (m/s)", lambda r: [s[0] for s in r.x]),
        ("w (m/s)", lambda r: [s[1] for s in r.x]),
        ("q (deg/s)", lambda r: [math.degrees(s[3]) for s in r.x]),
        ("thrust/motor (N)", lambda r: [c[0] for c in r.cmd]),
        ("elevator (deg)", lambda r: [c[2] for c in r.cmd]),
    )
    fig, ax = plt.subplots(len(names), 1, figsize=(8, 12), sharex=True)
    for i, (label, fn) in enumerate(names):
        for r in runs:
            ax[i].plot(r.t, fn(r), label=r.law, color=COLOURS[r.law], lw=1.0 if r.law == "LQRs" else 1.5)
        if i == 0:
            ax[i].plot(runs[0].t, runs[0].href, "k--", lw=0.7, label="h_ref")
            ax[i].legend(loc="lower right")
        ax[i].set_ylabel(label)
    ax[-1].set_xlabel("time (s)")
    fig.suptitle(f"airship (seed 000), {scenario}: PID (orange), LQR (blue), LQR speed-hold (green)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def study(scenarios, seed: int = 0) -> list[tuple[Run, dict]]:
    rows = []
    for sc in scenarios:
        for law in LAWS:
            r = simulate_vehicle(sc, law, seed) if sc.startswith(VEHICLE_PREFIX) else simulate(sc, law)
            rows.append((r, metrics(r)))
    return rows


def run(scenario: str, seed: int, png_prefix: str) -> int:
    """The compare tool's entry. `seed` seeds the vehicle scenarios' sensors; the seed's own
    setting has no noise."""
    if scenario not in SCENARIOS:
        print(f"unknown airship scenario {scenario!r}; choose from {', '.join(SCENARIOS)}", file=sys.stderr)
        return 2
    if scenario == "all":
        chosen = SEED_SCENARIOS
    elif scenario == "vehicle-all":
        chosen = tuple(VEHICLE_PREFIX + n for n in SEED_SCENARIOS)
    else:
        chosen = (scenario,)
    rows = study(chosen, seed)
    print(table(rows))
    if "gust-x" in chosen:
        print("\n".join(finding_lines(gust_x_finding())))
    for sc in chosen:
        runs = [r for r, _ in rows if r.scenario == sc]
        path = f"{png_prefix}-{sc}.png"
        plot(sc, runs, path)
        print(f"wrote {path}")
    return 0
