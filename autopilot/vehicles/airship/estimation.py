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
from autopilot.vehicles.airship.laws import LongState


def track_quat(pitch_rad: float, cy: float, sy: float) -> tuple[float, float, float, float]:
    """frames.euler_to_quat(0.0, pitch_rad, yaw) given cy, sy = cos(yaw / 2), sin(yaw / 2) (a
    fixed track's, computed once): the same operations on the same values, so the same bits.
    With roll 0, cr = 1.0 and sr = 0.0, and each of its products cr * cp * cy is
    (cr * cp) * cy: the four (cr|sr) * (cp|sp) products are formed once here."""
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cr_cp, sr_sp, sr_cp, cr_sp = 1.0 * cp, 0.0 * sp, 0.0 * cp, 1.0 * sp
    return (cr_cp * cy + sr_sp * sy, sr_cp * cy - cr_sp * sy, cr_sp * cy + sr_cp * sy, cr_cp * sy - sr_sp * cy)


class TrackTrig:
    """cos, sin of a heading and of half of it, recomputed only when the heading changes."""

    __slots__ = ("heading_rad", "c", "s", "cy", "sy")

    def __init__(self, heading_rad: float) -> None:
        self.heading_rad = heading_rad
        self.c, self.s = math.cos(heading_rad), math.sin(heading_rad)
        self.cy, self.sy = math.cos(heading_rad / 2), math.sin(heading_rad / 2)

    def of(self, heading_rad: float) -> TrackTrig:
        """This one if it is for this very heading object, else a new one (identity, not
        equality: -0.0 == 0.0, but their sines differ in sign)."""
        return self if heading_rad is self.heading_rad else TrackTrig(heading_rad)


class TrackEstimator:
    """Wraps an `Estimator`; `heading_rad` is the track (fixed at construction or on a new home)."""

    def __init__(self, estimator: Estimator, heading_rad: float) -> None:
        self.inner = estimator
        self.heading_rad = heading_rad
        self._trig = TrackTrig(heading_rad)
        self.bind_feeds()

    def bind_feeds(self) -> None:
        """The sample feeds imu, gps, baro, mag are the shared estimator's own methods, bound
        here (one call less per sample than forwarding); bind again if it swaps its own."""
        e = self.inner
        self.imu, self.gps, self.baro, self.mag = e.imu, e.gps, e.baro, e.mag

    @property
    def position_ok(self) -> bool:
        return self.inner.position_ok

    def along(self, v_ne: tuple[float, float]) -> float:
        return v_ne[0] * math.cos(self.heading_rad) + v_ne[1] * math.sin(self.heading_rad)

    def estimate(self) -> Estimate:
        e = self.inner.estimate()
        tr = self._trig = self._trig.of(self.heading_rad)
        c, s, psi = tr.c, tr.s, self.heading_rad
        p, v, a = e.pos_ned_m, e.vel_ned_mps, e.accel_ned_mps2
        xt = p[0] * c + p[1] * s  # self.along(...), with the cached cos and sin
        vt = v[0] * c + v[1] * s
        at = a[0] * c + a[1] * s
        pitch = e.euler_rad[1]  # quat_to_euler(e.q_ned_frd), computed by the estimator
        return Estimate(
            e.time_us,
            track_quat(pitch, tr.cy, tr.sy),
            (0.0, pitch, psi),
            (0.0, e.rates_frd_rads[1], 0.0),
            (xt * c, xt * s, p[2]),
            (vt * c, vt * s, v[2]),
            (at * c, at * s, a[2]),
            e.origin,
            e.attitude_ok,
            e.position_ok,
        )


def longitudinal(e: Estimate, heading_rad: float, home_down_m: float = 0.0) -> LongState:
    """The seed's six states from a track-projected estimate; h is above home (NED down of
    home `home_down_m` in the estimator's frame)."""
    return longitudinal_cs(e, math.cos(heading_rad), math.sin(heading_rad), home_down_m)


def longitudinal_cs(e: Estimate, c: float, s: float, home_down_m: float = 0.0) -> LongState:
    """`longitudinal` given the heading's cos c and sin s."""
    p, v = e.pos_ned_m, e.vel_ned_mps
    xt = p[0] * c + p[1] * s
    vt = v[0] * c + v[1] * s
    vup = -v[2]
    th = e.euler_rad[1]
    ct_, st = math.cos(th), math.sin(th)
    return LongState(vt * ct_ + vup * st, vt * st - vup * ct_, th, e.rates_frd_rads[1], xt, home_down_m - p[2])
