"""The SIM_ parameters of every vehicle in one table: each row is a parameter's spec, the model
attribute it sets (vehicle attribute, model attribute, parameter value -> model value) and the
vehicles that have it, with their own default, range, text or target where they differ.
VEHICLE_ORDER gives each vehicle's rows in its parameter-index order. A row with no target is
read by the vehicle where it is used (wind, gusts) or handled by its `on_sim_param` hook."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from autopilot.params import ParamSpec, int_spec

Target = tuple[str, str, Callable[[float], object]] | None


@dataclass(frozen=True)
class SimRow:
    spec: ParamSpec
    target: Target = None
    vehicles: dict[str, dict] = field(default_factory=dict)  # vehicle -> overrides (spec fields, "target")

    def for_vehicle(self, vehicle: str) -> tuple[ParamSpec, Target]:
        over = dict(self.vehicles.get(vehicle, {}))
        target = over.pop("target", self.target)
        return (replace(self.spec, **over) if over else self.spec), target


def _ahrs_noise(v: float) -> tuple[float, float]:
    return math.radians(v), math.radians(2 * v)


ALL = ("copter", "airship", "dora", "b747")
_ = {}  # no override: the row as written
ROWS = [
    SimRow(
        ParamSpec("SIM_GYR_RND", 0.1, 0.0, 10.0, "deg/s", "gyro white noise, 1-sigma"),
        ("imu", "gyro_noise_rads", math.radians),
        {
            "copter": _,
            "airship": _,
            "b747": dict(
                default=0.02, max=5.0, doc="rate gyro white noise, 1-sigma", target=("gyro", "noise_rads", math.radians)
            ),
        },
    ),
    SimRow(
        ParamSpec("SIM_AHRS_RND", 0.05, 0.0, 5.0, "deg", "AHRS roll noise, 1-sigma (heading 2x)"),
        ("ahrs", "roll_noise_rad,heading_noise_rad", _ahrs_noise),
        {"b747": _},
    ),
    SimRow(
        ParamSpec("SIM_BETA_RND", 0.05, 0.0, 5.0, "deg", "sideslip vane noise, 1-sigma"),
        ("vane", "noise_rad", math.radians),
        {"b747": _},
    ),
    SimRow(
        ParamSpec("SIM_ACC_RND", 0.05, 0.0, 5.0, "m/s/s", "accelerometer white noise, 1-sigma"),
        ("imu", "accel_noise_mps2", float),
        {"copter": _, "airship": _},
    ),
    SimRow(
        ParamSpec("SIM_BARO_RND", 0.2, 0.0, 10.0, "m", "barometer noise as altitude, 1-sigma"),
        ("baro", "noise_m", float),
        {"copter": _, "airship": dict(default=0.1)},
    ),
    SimRow(
        ParamSpec("SIM_GPS_NOISE", 0.3, 0.0, 20.0, "m", "GPS position error, 1-sigma (5 s correlated)"),
        ("gps", "noise_m", float),
        {"copter": _, "airship": _, "b747": _},
    ),
    SimRow(
        ParamSpec("SIM_GPS_VNOISE", 0.05, 0.0, 5.0, "m/s", "GPS velocity noise, 1-sigma"),
        ("gps", "vel_noise_mps", float),
        {"copter": _, "airship": _, "b747": _},
    ),
    SimRow(
        int_spec("SIM_GPS_DISABLE", 0, 0, 1, "1 = GPS reports no fix"),
        ("gps", "enabled", lambda v: v == 0),
        {v: _ for v in ALL},
    ),
    SimRow(
        ParamSpec("SIM_GPS_SCALE", 1.0, 0.0, 5.0, "", "GPS error as a multiple of the seed's budget"),
        ("gps", "scale", float),
        {"dora": _},
    ),
    SimRow(
        ParamSpec("SIM_MAG_RND", 3.0, 0.0, 200.0, "mGauss", "magnetometer noise, 1-sigma"),
        ("mag", "noise_gauss", lambda v: v / 1000.0),
        {
            "copter": _,
            "airship": _,
            "dora": dict(
                default=0.1,
                max=1.0,
                units="rad",
                doc="compass noise, 1-sigma (seed: 0.1)",
                target=("compass", "sigma_rad", float),
            ),
        },
    ),
    SimRow(
        ParamSpec("SIM_WIND_SPD", 0.0, 0.0, 40.0, "m/s", "steady wind speed"),
        ("wind", "speed_mps", float),
        {
            "copter": _,
            "airship": dict(max=10.0, doc="steady wind speed (its along-track part acts)"),
            "b747": dict(max=60.0, doc="steady wind speed (drifts the ground track)"),
            "dora": dict(max=15.0, target=None),
        },
    ),
    SimRow(
        ParamSpec("SIM_WIND_DIR", 180.0, 0.0, 360.0, "deg", "direction the wind blows from"),
        ("wind", "from_deg", float),
        {"copter": _, "airship": _, "b747": _, "dora": dict(target=None)},
    ),
    SimRow(
        ParamSpec("SIM_WIND_DN", 0.0, -3.0, 3.0, "m/s", "steady vertical wind, positive down"), None, {"airship": _}
    ),
    SimRow(
        ParamSpec("SIM_WIND_TURB", 0.0, 0.0, 10.0, "m/s", "turbulence, 1-sigma"),
        ("wind", "turbulence_mps", float),
        {
            "copter": _,
            "airship": dict(max=3.0),
            "b747": dict(doc="turbulence, 1-sigma (its lateral part is the seed's v_g)"),
        },
    ),
    SimRow(
        ParamSpec("SIM_GUST_X", 2.0, -5.0, 5.0, "m/s", "gust air velocity along body X (+ tailwind; seed 2)"),
        None,
        {"airship": _},
    ),
    SimRow(
        ParamSpec("SIM_GUST_Z", 0.0, -5.0, 5.0, "m/s", "gust air velocity along body Z (+ down)"), None, {"airship": _}
    ),
    SimRow(ParamSpec("SIM_GUST_DUR", 5.0, 0.1, 60.0, "s", "gust duration (seed 5 s)"), None, {"airship": _}),
    SimRow(
        int_spec("SIM_GUST_START", 0, 0, 1, "write 1: a gust starts now; back to 0 at its end"),
        None,
        {"airship": _},
    ),
    SimRow(
        ParamSpec("SIM_GUST_SPD", 0.0, 0.0, 10.0, "m/s", "1-cosine gust (seed Eq.35) amplitude; setting it starts one"),
        None,
        {"dora": _},
    ),
    SimRow(ParamSpec("SIM_GUST_DIR", 0.0, 0.0, 360.0, "deg", "direction the gust blows from"), None, {"dora": _}),
    SimRow(ParamSpec("SIM_GUST_LEN", 5.0, 0.5, 120.0, "s", "gust rise time dm (Eq.35) and hold"), None, {"dora": _}),
    SimRow(
        int_spec("SIM_SEED_WIND", 0, 0, 1, "1 = the seed's wind (4 m/s from 15 deg at 3 s, 5 deg at 30 s) from now"),
        None,
        {"dora": _},
    ),
    SimRow(
        ParamSpec("SIM_BATT_VOLTAGE", 12.6, 6.0, 60.0, "V", "full battery voltage"),
        None,
        {"copter": _, "airship": _, "dora": _},
    ),
    SimRow(
        ParamSpec(
            "SIM_RATE_HZ",
            1200,
            400,
            4800,
            "Hz",
            "physics rate, a multiple of the 400 Hz control rate; read at start (lower is faster)",
            integer=True,
        ),
        None,
        {"copter": _},
    ),
]
_BY_NAME = {r.spec.name: r for r in ROWS}

# the shared 3D sensor models' noise parameters (plants/common/sensors.py), in index order
_SENSORS_3D = ("GYR_RND", "ACC_RND", "BARO_RND", "GPS_NOISE", "GPS_VNOISE", "GPS_DISABLE", "MAG_RND")

# each vehicle's SIM_ parameters in their parameter-index order (kept as they were numbered)
VEHICLE_ORDER = {
    "copter": (*_SENSORS_3D, "WIND_SPD", "WIND_DIR", "WIND_TURB", "BATT_VOLTAGE"),
    "airship": (
        *_SENSORS_3D,
        "WIND_SPD",
        "WIND_DIR",
        "WIND_DN",
        "WIND_TURB",
        "GUST_X",
        "GUST_Z",
        "GUST_DUR",
        "GUST_START",
        "BATT_VOLTAGE",
    ),
    "b747": (
        "GYR_RND",
        "AHRS_RND",
        "BETA_RND",
        "GPS_NOISE",
        "GPS_VNOISE",
        "GPS_DISABLE",
        "WIND_SPD",
        "WIND_DIR",
        "WIND_TURB",
    ),
    "dora": (
        "WIND_SPD",
        "WIND_DIR",
        "GUST_SPD",
        "GUST_DIR",
        "GUST_LEN",
        "SEED_WIND",
        "GPS_DISABLE",
        "GPS_SCALE",
        "MAG_RND",
        "BATT_VOLTAGE",
    ),
}


def sim_specs(vehicle: str) -> list[ParamSpec]:
    """The vehicle's SIM_ parameter specs, in its order."""
    return [_BY_NAME["SIM_" + n].for_vehicle(vehicle)[0] for n in VEHICLE_ORDER[vehicle]]


def sim_spec(vehicle: str, name: str) -> ParamSpec:
    """One SIM_ parameter's spec for `vehicle` (for a row placed after the vehicle's others)."""
    return _BY_NAME[name].for_vehicle(vehicle)[0]


def sim_target(vehicle: str, name: str) -> Target:
    """What setting `name` changes on `vehicle`'s models, or None."""
    row = _BY_NAME.get(name)
    if row is None or vehicle not in row.vehicles:
        return None
    return row.for_vehicle(vehicle)[1]


def apply_sim_target(obj, target: Target, value: float) -> bool:
    """Set the target's model attribute(s) on `obj` from a parameter value; False if no target."""
    if target is None:
        return False
    owner, attrs, convert = target
    model, v = getattr(obj, owner), convert(value)
    names = attrs.split(",")
    for name, part in zip(names, v if len(names) > 1 else (v,)):
        setattr(model, name, part)
    return True
