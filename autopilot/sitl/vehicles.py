"""The vehicle registry: `--plant NAME` -> the vehicle class and its seed-study module.

A vehicle class is built as `cls(home=(lat, lon, alt_m, hdg_deg), seed=int, params_file=None)`
and provides what docs/adding-a-vehicle.md lists (`params`, `stack`, `sched`, `add_task`,
`MAV_TYPE`, `banner()`, `messages(server)`, `time_s`, `run_for`, `run_until`). A study module
provides `SCENARIOS`, `DEFAULT_SCENARIO` and `run(scenario, seed, png_prefix) -> int`.
Entries are imported lazily, so one vehicle's imports never slow another's start-up."""

from __future__ import annotations

import importlib
from dataclasses import dataclass


@dataclass(frozen=True)
class PlantEntry:
    vehicle: str  # "module:Class"
    study: str  # module with SCENARIOS, DEFAULT_SCENARIO, run()
    summary: str


PLANTS: dict[str, PlantEntry] = {
    "quadcopter": PlantEntry(
        "autopilot.sitl.copter:SimVehicle", "autopilot.analysis.compare", "seed 002 quadcopter (ArduCopter modes)"
    ),
    "b747": PlantEntry(
        "autopilot.sitl.b747:B747Vehicle",
        "autopilot.vehicles.b747.study",
        "seed 003 Boeing 747, lateral-directional, published model (ArduPlane modes)",
    ),
    "b747-consistent": PlantEntry(
        "autopilot.sitl.b747:B747ConsistentVehicle",
        "autopilot.vehicles.b747.study",
        "seed 003 Boeing 747, dimensionally consistent model (ArduPlane modes)",
    ),
    "airship": PlantEntry(
        "autopilot.sitl.airship:AirshipVehicle",
        "autopilot.vehicles.airship.study",
        "seed 000 airship, longitudinal (Blimp modes)",
    ),
    "dora": PlantEntry(
        "autopilot.sitl.dora:DoraVehicle",
        "autopilot.vehicles.dora.study",
        "seed 001 DORA airship, hover under wind with LQG (Blimp modes)",
    ),
}


def _load(path: str):
    module, _, attr = path.partition(":")
    mod = importlib.import_module(module)
    return getattr(mod, attr) if attr else mod


def vehicle_class(plant: str):
    return _load(PLANTS[plant].vehicle)


def study_module(plant: str):
    return _load(PLANTS[plant].study)


def build_vehicle(plant: str, home, seed: int = 0, params_file: str | None = None):
    return vehicle_class(plant)(home=home, seed=seed, params_file=params_file)
