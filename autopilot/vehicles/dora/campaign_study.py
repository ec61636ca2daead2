"""Seed 001's study loop as campaign runs: one hover (`study.simulate`, the seed's six-state
observers, simulated time) per case, with the LQR weights and observer choice taken from the
vehicle's own parameters (EST_TYPE, DLQ_*, DOBS_POLE) and each invented plant value scaled by a
study-only factor `PS_*` (docs/dora.md, "Invented parameters"), so a campaign can sweep them.

The factors are not vehicle parameters: the whole-vehicle flights refuse them (a failed row),
and the vehicle's own table does not list them."""

from __future__ import annotations

from dataclasses import replace

from autopilot.params import ParamSpec
from autopilot.vehicles.dora import study as st
from autopilot.vehicles.dora.design import DoraGains
from plants.dora.seed import SEED_001

# factor name -> the DoraParams fields it scales (all invented: plants/dora/seed.py says how)
INVENTED = {
    "PS_MASS": ("mass_kg",),
    "PS_IZ": ("iz_kgm2",),
    "PS_ADDED": ("k1", "k2", "k3"),
    "PS_CX": ("cx1_m2", "cx2_m2"),
    "PS_CY": ("cy1_m2", "cy2_m2", "cy3_m2"),
    "PS_CN": ("cn1_m3", "cn2_m3", "cn3_m3"),
    "PS_CNR": ("cnr_m2s",),
    "PS_DAMP": ("lin_damp_uv_nspm", "lin_damp_r_nmsprad"),
    "PS_THRUST": ("thrust_max_n", "thrust_min_n"),
}
SCALE_SPECS = {
    n: ParamSpec(n, 1.0, 0.1, 10.0, "", f"study only: factor on DORA's invented {', '.join(f)}")
    for n, f in INVENTED.items()
}
# one at a time, as a campaign product: PS_WHICH (0 none, i the i-th of INVENTED) x PS_FACTOR
ONE_AT_A_TIME = tuple(INVENTED)
SCALE_SPECS["PS_WHICH"] = ParamSpec(
    "PS_WHICH", 0, 0, len(INVENTED), "", "study only: which invented value PS_FACTOR scales (0 none)", integer=True
)
SCALE_SPECS["PS_FACTOR"] = ParamSpec("PS_FACTOR", 1.0, 0.1, 10.0, "", "study only: factor for PS_WHICH")


def factors_of(params: dict) -> dict:
    """The PS_ factors a case asks for: the named ones, and PS_WHICH's PS_FACTOR."""
    out = {k: float(v) for k, v in params.items() if k in INVENTED}
    which = int(params.get("PS_WHICH", 0))
    if which:
        name = ONE_AT_A_TIME[which - 1]
        out[name] = out.get(name, 1.0) * float(params.get("PS_FACTOR", 1.0))
    return out


def scaled_params(factors: dict):
    """SEED_001 with every field of each PS_ factor multiplied by it."""
    changes = {}
    for name, k in factors.items():
        for f in INVENTED[name]:
            changes[f] = getattr(SEED_001, f) * float(k)
    return replace(SEED_001, **changes)


def gains_from(params: dict) -> DoraGains:
    g = DoraGains(disturbance=False)
    q = list(g.q_lqr)
    for i, n in enumerate(("DLQ_Q_X", "DLQ_Q_Y", "DLQ_Q_PSI", "DLQ_Q_U", "DLQ_Q_V", "DLQ_Q_R")):
        if n in params:
            q[i] = float(params[n])
    return replace(
        g,
        q_lqr=tuple(q),
        r_lqr=float(params.get("DLQ_R", g.r_lqr)),
        obs_pole_rads=float(params.get("DOBS_POLE", g.obs_pole_rads)),
    )


def hover(params: dict, seed: int, seconds: float) -> dict:
    """One study hover in the seed's wind; metrics in m (D, D after 90 s, estimation error D,
    largest distance from the setpoint) and N (mean |T1| + |T2|)."""
    config = int(params.get("EST_TYPE", 3))
    plant = scaled_params(factors_of(params))
    d = st.build_design(gains_from(params), params=plant)
    m = st.metrics(st.simulate(config, "lqr", seconds, seed, d=d, params=plant))
    return {
        "diameter_m": m.diameter_m,
        "late_diameter_m": m.settled_diameter_m,
        "est_err_diameter_m": m.est_err_diameter_m,
        "max_dist_m": m.max_dist_m,
        "mean_thrust_n": m.mean_thrust_n,
    }
