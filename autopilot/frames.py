"""Frame conventions in one place: NED world, FRD body, scalar-first quaternions (w, x, y, z)
that rotate FRD vectors into NED, Z-Y-X Euler angles, and a flat-earth geodetic mapping."""

from __future__ import annotations

import math
from collections.abc import Sequence

EARTH_RADIUS_M = 6378137.0  # WGS-84 equatorial radius


def quat_to_euler(q: Sequence[float]) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in rad, Z-Y-X sequence, from a body->NED quaternion."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    pitch = math.asin(1.0 if s > 1.0 else -1.0 if s < -1.0 else s)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def euler_to_quat(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def quat_mul(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def rotate_frd_to_ned(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    w, x, y, z = q
    vx, vy, vz = v
    return (
        (1 - 2 * (y * y + z * z)) * vx + 2 * (x * y - w * z) * vy + 2 * (x * z + w * y) * vz,
        2 * (x * y + w * z) * vx + (1 - 2 * (x * x + z * z)) * vy + 2 * (y * z - w * x) * vz,
        2 * (x * z - w * y) * vx + 2 * (y * z + w * x) * vy + (1 - 2 * (x * x + y * y)) * vz,
    )


def rotate_ned_to_frd(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    w, x, y, z = q
    return rotate_frd_to_ned((w, -x, -y, -z), v)


def wrap_pi(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def ned_to_geodetic(
    origin_lat_deg: float, origin_lon_deg: float, origin_alt_m: float, n_m: float, e_m: float, d_m: float
) -> tuple[float, float, float]:
    """Flat-earth offset from an origin (good to centimetres over a few km)."""
    lat = origin_lat_deg + math.degrees(n_m / EARTH_RADIUS_M)
    lon = origin_lon_deg + math.degrees(e_m / (EARTH_RADIUS_M * math.cos(math.radians(origin_lat_deg))))
    return lat, lon, origin_alt_m - d_m


def geodetic_to_ne(origin_lat_deg: float, origin_lon_deg: float, lat_deg: float, lon_deg: float) -> tuple[float, float]:
    """North/east metres of a point from an origin (inverse of `ned_to_geodetic`)."""
    n = math.radians(lat_deg - origin_lat_deg) * EARTH_RADIUS_M
    e = math.radians(lon_deg - origin_lon_deg) * EARTH_RADIUS_M * math.cos(math.radians(origin_lat_deg))
    return n, e
