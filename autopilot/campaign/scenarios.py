"""What each plant can fly in a campaign: its controllers (named sets of parameters) and its
scenarios, each a function `(plant, params, seed) -> {metric: float}` that builds the vehicle
from the registry, flies it in simulated time and measures it.

The scenarios are the seed studies' own (`python -m autopilot compare`), called through the
registry's study module with the campaign's parameters, plus two flown through the in-process
MAVLink link (`autopilot.campaign.flights`): DORA's hover in the seed's wind, and any QGC WPL
mission file, flown as `gcs_tools fly-mission` flies it. No Dask here."""

from __future__ import annotations

import functools
import math
import os

from autopilot.sitl.vehicles import PLANTS, study_module, vehicle_class

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# name -> the parameters that select it. "default" is the vehicle's own default law.
_QUAD = {"pid": {"CTRL_TYPE": 0}, "lqr": {"CTRL_TYPE": 1}, "sfb": {"CTRL_TYPE": 2}}  # sfb: seed 002 SFB-Fuzzy
_QUAD_LAW = {0: "PID", 1: "LQR", 2: "SFB"}
_AIRSHIP = {
    "pid": {"CTRL_TYPE": 0},
    "lqr": {"CTRL_TYPE": 1, "LQR_XE_MODE": 1},
    "lqrs": {"CTRL_TYPE": 1, "LQR_XE_MODE": 0},
}
_DORA = {
    "obs1": {"CTRL_TYPE": 1, "EST_TYPE": 1},
    "obs2": {"CTRL_TYPE": 1, "EST_TYPE": 2},
    "obs3": {"CTRL_TYPE": 1, "EST_TYPE": 3},
    "pid": {"CTRL_TYPE": 0},
}
_B747 = {"pid": {"CTRL_TYPE": 0}, "lqr": {"CTRL_TYPE": 1}, "pp": {"CTRL_TYPE": 2}}
CONTROLLERS = {"quadcopter": _QUAD, "airship": _AIRSHIP, "dora": _DORA, "b747": _B747, "b747-consistent": _B747}
_AIRSHIP_LAW = {"pid": "PID", "lqr": "LQR", "lqrs": "LQRs", "default": "LQR"}


def plants() -> tuple[str, ...]:
    return tuple(PLANTS)


def controllers(plant: str) -> tuple[str, ...]:
    return ("default", *CONTROLLERS.get(plant, {}))


def controller_params(plant: str, controller: str) -> dict:
    return dict(CONTROLLERS.get(plant, {}).get(controller, {}))


@functools.cache
def _param_table(plant: str):
    return vehicle_class(plant)().params


def param_spec(plant: str, name: str):
    """The ParamSpec of `name` on `plant`, or None if the vehicle has no such parameter (DORA's
    study-only PS_ factors count, for its study-* scenarios)."""
    store = _param_table(plant)
    if name in store:
        return store.spec(name)
    if plant == "dora":
        from autopilot.vehicles.dora.campaign_study import SCALE_SPECS

        return SCALE_SPECS.get(name)
    return None


def is_mission(scenario: str) -> bool:
    return scenario.endswith(".waypoints")


def mission_path(scenario: str) -> str:
    """An absolute path as given; a relative one from the working directory if it is there,
    else from the checkout's root (where a worker started elsewhere finds missions/)."""
    if os.path.isabs(scenario):
        return scenario
    return os.path.abspath(scenario) if os.path.exists(scenario) else os.path.join(ROOT, scenario)


# ---- the studies' scenarios -------------------------------------------------------------------
def _flat(per_axis: dict[str, dict[str, float]]) -> dict[str, float]:
    if len(per_axis) == 1:
        return dict(next(iter(per_axis.values())))
    return {f"{ax}_{k}": v for ax, m in per_axis.items() for k, v in m.items()}


def _quad(scenario: str):
    def run(plant: str, params: dict, seed: int) -> dict:
        study = study_module(plant)
        ctrl = int(params.get("CTRL_TYPE", 0))
        r = study.run_scenario(scenario, ctrl, _QUAD_LAW[ctrl], seed, params=params)
        if r.note:
            raise ScenarioNotApplicable(r.note)
        return _flat(study.metrics(r, scenario))

    return run


def _airship(scenario: str):
    def run(plant: str, params: dict, seed: int) -> dict:
        study = study_module(plant)
        law = params.pop("_law")
        return study.metrics(study.simulate_vehicle(scenario, law, seed, params=params))

    return run


def _b747(which: str):
    def run(plant: str, params: dict, seed: int) -> dict:
        study = study_module(plant)
        ctrl = int(params.pop("CTRL_TYPE", 1))
        fn = study.heading_step if which == "heading-step" else study.circuit
        return fn(ctrl, seed, params)[2]

    return run


def _dora_hover(seconds: float, seed_wind: bool):
    def run(plant: str, params: dict, seed: int) -> dict:
        from autopilot.campaign.flights import dora_hover

        if any(k.startswith("PS_") for k in params):
            raise ScenarioNotApplicable("PS_ factors scale the study's plant: use a study-* scenario")

        return dora_hover(plant, params, seed, seconds, seed_wind)

    return run


def _dora_study(seconds: float):
    def run(plant: str, params: dict, seed: int) -> dict:
        from autopilot.vehicles.dora.campaign_study import hover

        return hover(params, seed, seconds)

    return run


class ScenarioNotApplicable(RuntimeError):
    """The scenario does not apply to this controller (a failed row with this reason)."""


SCENARIOS = {
    "quadcopter": {n: _quad(n) for n in ("step-xyz", "attitude", "altitude-ramp")},
    "airship": {
        n: _airship(n)
        for n in ("vehicle-ramp-gentle", "vehicle-ramp-steep", "vehicle-gust-x", "vehicle-gust-z", "vehicle-gust-xz")
    },
    "dora": {
        "wind-hover": _dora_hover(600.0, True),
        "wind-hover-60s": _dora_hover(60.0, True),
        "wind-hover-20s": _dora_hover(20.0, True),  # a short smoke run of the same flight
        "still-air": _dora_hover(600.0, False),
        # the study's own loop (fast): seed observers, LQR weights and PS_ plant factors
        "study-wind-hover": _dora_study(600.0),
        "study-wind-hover-300s": _dora_study(300.0),
    },
    "b747": {"heading-step": _b747("heading-step"), "mission": _b747("mission")},
    "b747-consistent": {},
}


def scenario_names(plant: str) -> tuple[str, ...]:
    return tuple(SCENARIOS.get(plant, {}))


def check_scenario(plant: str, scenario) -> str | None:
    """None if `plant` can fly `scenario`, else why not."""
    if not isinstance(scenario, str):
        return f"{scenario!r} is not a scenario name"
    if is_mission(scenario):
        path = mission_path(scenario)
        if not os.path.isfile(path):
            return f"mission file {scenario!r} not found"
        from autopilot.campaign.flights import read_mission

        try:
            read_mission(path)
        except ValueError as exc:
            return f"mission file {scenario!r}: {exc}"
        return None
    if scenario not in SCENARIOS.get(plant, {}):
        names = ", ".join(scenario_names(plant)) or "none of its own"
        return f"{plant} has no scenario {scenario!r}; it has {names}, or a mission file (*.waypoints)"
    return None


def run_scenario(
    plant: str, controller: str, scenario: str, seed: int, params: dict, limits: dict | None = None
) -> dict:
    """Fly one case; returns its metrics. Raises on failure (the runner records it). `limits`
    (the spec's time_limit_s, no_progress_s) end a mission flight early (mission_end.py)."""
    p = {**params, **controller_params(plant, controller)}
    if plant == "airship":
        p["_law"] = _AIRSHIP_LAW[controller]
    if is_mission(scenario):
        p.pop("_law", None)
        from autopilot.campaign.flights import fly_mission

        return fly_mission(plant, p, seed, mission_path(scenario), limits)
    out = SCENARIOS[plant][scenario](plant, p, seed)
    # a column in upper case is a parameter axis (report.cell_axes): compare's IAE / ISE of a
    # one-axis scenario are metrics, so they are stored as iae / ise
    return {(k.lower() if k.isupper() else k): float(v) if v is not None else math.nan for k, v in out.items()}
