"""The airship's state estimate: the shared sensor-only `Estimator` (complementary attitude
filter + Kalman position/velocity from IMU, GPS, baro, mag), projected onto the fixed track.

The airship flies in the vertical plane along the track heading psi (the home heading). Its
estimate keeps the 3D `Estimate` shape for the telemetry builders: position and velocity are
the along-track components written back in NED (cross-track dropped), Euler angles are
(0, theta, psi). `longitudinal()` gives the seed's states [u, w, theta, q, x_e, h] from it:
    u = v_t cos(theta) + v_up sin(theta),   w = v_t sin(theta) - v_up cos(theta)
(the inverse of App. D's x_e_dot = u cos(theta) + w sin(theta), h_dot = u sin(theta) - w cos(theta)),
ground-relative, as the seed's controllers fly them (the seed has no wind and no airspeed sensor)."""

from __future__ import annotations

import math

from autopilot.estimation import Estimate, Estimator
from autopilot.frames import euler_to_quat
from autopilot.vehicles.airship.laws import LongState


class TrackEstimator:
    """Wraps an `Estimator`; `heading_rad` is the track (fixed at construction or on a new home)."""

    def __init__(self, estimator: Estimator, heading_rad: float) -> None:
        self.inner = estimator
        self.heading_rad = heading_rad

    # the sample feeds are the shared estimator's
    def imu(self, s) -> None:
        self.inner.imu(s)

    def gps(self, s) -> None:
        self.inner.gps(s)

    def baro(self, s) -> None:
        self.inner.baro(s)

    def mag(self, s) -> None:
        self.inner.mag(s)

    @property
    def position_ok(self) -> bool:
        return self.inner.position_ok

    def along(self, v_ne: tuple[float, float]) -> float:
        return v_ne[0] * math.cos(self.heading_rad) + v_ne[1] * math.sin(self.heading_rad)

    def estimate(self) -> Estimate:
        e = self.inner.estimate()
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        xt = self.along(e.pos_ned_m[:2])
        vt = self.along(e.vel_ned_mps[:2])
        at = self.along(e.accel_ned_mps2[:2])
        pitch = e.euler_rad[1]  # quat_to_euler(e.q_ned_frd), computed by the estimator
        return Estimate(
            time_us=e.time_us,
            q_ned_frd=euler_to_quat(0.0, pitch, self.heading_rad),
            euler_rad=(0.0, pitch, self.heading_rad),
            rates_frd_rads=(0.0, e.rates_frd_rads[1], 0.0),
            pos_ned_m=(xt * c, xt * s, e.pos_ned_m[2]),
            vel_ned_mps=(vt * c, vt * s, e.vel_ned_mps[2]),
            accel_ned_mps2=(at * c, at * s, e.accel_ned_mps2[2]),
            origin=e.origin,
            attitude_ok=e.attitude_ok,
            position_ok=e.position_ok,
        )


def longitudinal(e: Estimate, heading_rad: float, home_down_m: float = 0.0) -> LongState:
    """The seed's six states from a track-projected estimate; h is above home (NED down of
    home `home_down_m` in the estimator's frame)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    xt = e.pos_ned_m[0] * c + e.pos_ned_m[1] * s
    vt = e.vel_ned_mps[0] * c + e.vel_ned_mps[1] * s
    vup = -e.vel_ned_mps[2]
    th = e.euler_rad[1]
    ct_, st = math.cos(th), math.sin(th)
    return LongState(
        vt * ct_ + vup * st, vt * st - vup * ct_, th, e.rates_frd_rads[1], xt, home_down_m - e.pos_ned_m[2]
    )
