"""`python -m autopilot compare`: one scenario under the PID cascade, LQR and seed 002's SFB-Fuzzy, on the
full stack (sensors, estimator, controllers, plant), in simulated time. Prints a metrics
table and writes a PNG of the responses and motor commands. Responses are truth (what the
vehicle did); "effort" is the integral of sum_i (motor_i - hover)^2, "sat_s" the time with a
motor at a limit; "ss_err" the mean error over the last second."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field

from autopilot.analysis.metrics import step_metrics
from autopilot.frames import quat_to_euler
from autopilot.vehicles.copter import modes as md

SCENARIOS = ("step-xyz", "attitude", "altitude-ramp")
LAWS = ((0, "PID"), (1, "LQR"), (2, "SFB"))  # SFB: seed 002's SFB-Fuzzy (CTRL_TYPE 2)


@dataclass
class Run:
    law: str
    t: list = field(default_factory=list)
    y: dict = field(default_factory=dict)  # axis -> response
    u: list = field(default_factory=list)  # motor outputs per sample
    refs: dict = field(default_factory=dict)  # axis -> (start, final)
    note: str = ""


# The seed's test is noise-free; a 0.4 m step is lost in the default 0.3 m GPS error, so the
# comparison runs with a 5 cm GPS (everything else, motors, lag, estimator, as in flight).
COMPARE_PARAMS = {"SIM_GPS_NOISE": 0.05}


def _hovering(ctrl: int, seed: int, params: dict | None = None):
    """The comparison's start: hovering at 10 m with COMPARE_PARAMS (and `params`)."""
    return hovering_copter(ctrl, seed, {**COMPARE_PARAMS, **(params or {})})


def hovering_copter(ctrl: int, seed: int, params: dict | None = None, settle_s: float = 4.0):
    """A quadcopter SITL (CTRL_TYPE ctrl, extra parameters) hovering at 10 m in GUIDED, settle_s
    after reaching it; returns (vehicle, copter stack)."""
    from autopilot.sitl.copter import SimVehicle

    v = SimVehicle(seed=seed, extra_params={**(params or {}), "CTRL_TYPE": ctrl})
    c = v.copter
    if not v.run_until(lambda: c.est.position_ok, 30):
        raise RuntimeError("no position estimate")
    c.set_mode(md.GUIDED)
    c.arm()
    c.takeoff(10.0)
    v.run_until(lambda: c.alt_above_home_m() > 9.7 and c.landed_state == 2, 40)
    v.run_for(settle_s)
    return v, c


def _record(v, c, run: Run, axes: dict, seconds: float, each=None) -> None:
    t0 = v.time_s
    for ax in axes:
        run.y[ax] = []

    def rec():
        if each is not None:
            each(v.time_s - t0)
        if v.sched.tick % 12 == 0:  # 100 Hz
            run.t.append(v.time_s - t0)
            for ax, fn in axes.items():
                run.y[ax].append(fn())
            run.u.append(list(c.outputs))
        return False

    v.run_until(rec, seconds)


def run_scenario(name: str, ctrl: int, law: str, seed: int = 3, params: dict | None = None) -> Run:
    """One scenario under CTRL_TYPE `ctrl`; `params` (e.g. SIM_WIND_SPD) are set at start,
    over COMPARE_PARAMS (what a campaign varies)."""
    v, c = _hovering(ctrl, seed, params)
    run = Run(law)
    x = v.x
    if name == "step-xyz":
        p = c.est.pos_ned_m
        run.refs = {"x": (x[0], x[0] + 0.4), "y": (x[1], x[1] + 0.4), "z": (-x[2], -x[2] + 0.4)}
        c.guided_position(p[0] + 0.4, p[1] + 0.4, p[2] - 0.4)
        _record(v, c, run, {"x": lambda: v.x[0], "y": lambda: v.x[1], "z": lambda: -v.x[2]}, 15.0)
    elif name == "attitude":
        if ctrl != 0:
            run.note = "n/a: a full-state position law; it takes no attitude setpoint"
            return run
        c.set_rc([1500, 1500, 1500, 1500], v.sched.time_us)
        c.set_mode(md.ALT_HOLD)
        v.run_for(1.0)
        step = 0.1 / math.radians(c.params["ANGLE_MAX"] / 100.0) * 500.0
        c.set_rc([int(round(1500 + step)), 1500, 1500, 1500], v.sched.time_us)
        target = (int(round(1500 + step)) - 1500) / 500.0 * math.radians(c.params["ANGLE_MAX"] / 100.0)
        run.refs = {"roll": (quat_to_euler(v.x[6:10])[0], target)}
        _record(
            v,
            c,
            run,
            {"roll": lambda: quat_to_euler(v.x[6:10])[0]},
            1.5,
            each=lambda t: c.set_rc([int(round(1500 + step)), 1500, 1500, 1500], v.sched.time_us),
        )
    elif name == "altitude-ramp":
        p = c.est.pos_ned_m
        a0 = -v.x[2]
        rate, climb = 1.0, 10.0
        run.refs = {"alt": (a0, a0 + climb)}

        def push(t):
            if v.sched.tick % 120 == 0:  # a GCS streaming targets at 10 Hz
                h = min(climb, rate * t)
                c.guided_position(p[0], p[1], p[2] - h, vel_ff_ned=(0.0, 0.0, -rate if h < climb else 0.0))

        _record(v, c, run, {"alt": lambda: -v.x[2]}, climb / rate + 8.0, each=push)
        run.ramp_rate = rate
    else:
        raise ValueError(f"unknown scenario {name!r}; choose from {', '.join(SCENARIOS)}")
    run.hover = c.params["MOT_THST_HOVER"]
    run.spin_min = c.params["MOT_SPIN_MIN"]
    return run


def metrics(run: Run, scenario: str) -> dict[str, dict[str, float]]:
    out = {}
    dt = 0.01
    effort = sum(sum((ui - run.hover) ** 2 for ui in u) for u in run.u) * dt
    sat = sum(dt for u in run.u if min(u) <= run.spin_min + 1e-9 or max(u) >= 1.0 - 1e-9)
    for ax, y in run.y.items():
        y0, yf = run.refs[ax]
        if scenario == "altitude-ramp":
            ref = [min(yf, y0 + run.ramp_rate * t) for t in run.t]
        else:
            ref = [yf] * len(y)
        err = [a - b for a, b in zip(y, ref)]
        sm = step_metrics(run.t, y, y0, yf)
        out[ax] = {
            "rise_s": sm.rise_s,
            "settle_s": sm.settling_s,
            "overshoot_pct": sm.overshoot_pct,
            "ss_err": abs(sum(err[-100:]) / max(1, len(err[-100:]))),
            "IAE": sum(abs(e) for e in err) * dt,
            "ISE": sum(e * e for e in err) * dt,
            "effort": effort,
            "sat_s": sat,
        }
    return out


def table(scenario: str, results: list[tuple[Run, dict]]) -> str:
    cols = ("rise_s", "settle_s", "overshoot_pct", "ss_err", "IAE", "ISE", "effort", "sat_s")
    head = f"{'law':5} {'axis':5} " + " ".join(f"{c:>13}" for c in cols)
    lines = [f"scenario {scenario}", head, "-" * len(head)]
    for run, m in results:
        if run.note:
            lines.append(f"{run.law:5} {run.note}")
            continue
        for ax, vals in m.items():
            lines.append(f"{run.law:5} {ax:5} " + " ".join(f"{vals[c]:13.4f}" for c in cols))
    return "\n".join(lines)


def plot(scenario: str, results: list[tuple[Run, dict]], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [r for r, _ in results if not r.note]
    axes = list(runs[0].y) if runs else []
    fig, ax = plt.subplots(len(axes) + 1, 1, figsize=(8, 2.4 * (len(axes) + 1)), sharex=True)
    for i, a in enumerate(axes):
        for r in runs:
            (line,) = ax[i].plot(r.t, [y - r.refs[a][0] for y in r.y[a]], label=r.law)
            ax[i].axhline(r.refs[a][1] - r.refs[a][0], color=line.get_color(), lw=0.6, ls="--")
        ax[i].set_ylabel(f"{a} from start")
        ax[i].legend(loc="lower right")
    for r in runs:
        ax[-1].plot(r.t, [sum(u) / len(u) for u in r.u], label=f"{r.law} mean motor")
    ax[-1].set_ylabel("motor (thrust frac)")
    ax[-1].set_xlabel("time after the step (s)")
    ax[-1].legend(loc="upper right")
    fig.suptitle(f"quadcopter, scenario {scenario}: PID cascade, LQR, SFB-Fuzzy")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def compare(scenario: str, seed: int = 3) -> list[tuple[Run, dict]]:
    results = []
    for ctrl, law in LAWS:
        run = run_scenario(scenario, ctrl, law, seed)
        results.append((run, {} if run.note else metrics(run, scenario)))
    return results


DEFAULT_SCENARIO = "step-xyz"


def run(scenario: str, seed: int, png_prefix: str) -> int:
    """The `python -m autopilot compare --plant quadcopter` entry: table to stdout, PNG per scenario."""
    names = SCENARIOS if scenario == "all" else (scenario,)
    for n in names:
        if n not in SCENARIOS:
            print(f"error: unknown scenario {n!r}; choose from {', '.join(SCENARIOS)} or all", file=sys.stderr)
            return 2
    for n in names:
        res = compare(n, seed)
        print(table(n, res))
        path = f"{png_prefix}-{n}.png"
        plot(n, res, path)
        print(f"wrote {path}\n")
    return 0
