"""Boundary types between the simulated hardware and the autopilot: sensor samples and
actuator outputs. Immutable records (NamedTuples: built at sensor rate, and a NamedTuple is
built several times faster than a frozen dataclass); units and frames are in the field names."""

from __future__ import annotations

from typing import NamedTuple

Vec3 = tuple[float, float, float]


class ImuSample(NamedTuple):
    time_us: int
    gyro_frd_rads: Vec3
    accel_frd_mps2: Vec3


class BaroSample(NamedTuple):
    time_us: int
    pressure_pa: float
    temperature_c: float


class GpsSample(NamedTuple):
    """A GNSS solution as a u-blox receiver reports it (quantised to its output units)."""

    time_us: int
    lat_e7: int
    lon_e7: int
    alt_msl_mm: int
    vel_ned_mps: Vec3
    fix_type: int  # 0 none, 3 = 3D fix (GPS_FIX_TYPE)
    num_sats: int
    eph_m: float
    epv_m: float


class MagSample(NamedTuple):
    time_us: int
    field_frd_gauss: Vec3


class ActuatorOutputs(NamedTuple):
    """Motor (0..1 thrust fraction) or servo (-1..1) commands, in output-channel order."""

    time_us: int
    values: tuple[float, ...]
    armed: bool


class BatterySample(NamedTuple):
    time_us: int
    voltage_v: float
    current_a: float


class AttitudeSample(NamedTuple):
    """An attitude and heading reference (IRS/AHRS) output: roll and true heading."""

    time_us: int
    roll_rad: float
    heading_rad: float  # 0 north, clockwise, in [-pi, pi)


class AirDataSample(NamedTuple):
    """Air data: true airspeed and the sideslip angle of a vane (positive wind from the right)."""

    time_us: int
    airspeed_mps: float
    sideslip_rad: float
