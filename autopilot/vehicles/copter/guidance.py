"""Waypoint navigation of the quadcopter (ArduCopter's AC_WPNav): a straight leg from the
position target to a point, flown by moving the target along it with a jerk-limited speed
profile at WPNAV_SPEED / WPNAV_ACCEL / WPNAV_JERK.

Pass-through ("fast") waypoints, as AC_WPNav's S-curves blend two legs: with a next leg set
(`set_next`), once this leg's target starts braking for its end the next leg's own profile
starts too and the two displacements add up, so the target rounds the corner without
stopping; the corner is cut by about half the braking distance. The leg ends (fly returns
True) when this leg's part reaches its end; `start` of the next leg then carries the next
leg's progress on."""

from __future__ import annotations

import math

LEG_SPEED_GAIN = 2.0  # 1/s, leg speed error to acceleration


class WaypointNav:
    """The current leg (start, end in NED) and the target's progress along it."""

    def __init__(self, copter) -> None:
        self.c = copter
        self.leg: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
        self._s = 0.0
        self._v = 0.0
        self._a = 0.0
        self.next_end: tuple[float, float, float] | None = None
        self._n = (0.0, 0.0, 0.0)  # the next leg's (s, v, a) while blending
        self._blending = False

    @property
    def active(self) -> bool:
        return self.leg is not None

    def clear(self) -> None:
        self.leg = None
        self.next_end = None
        self._blending = False

    @property
    def passing(self) -> bool:
        """True if the leg flows into a next one (its end is a pass-through waypoint)."""
        return self.leg is not None and self.next_end is not None

    def set_next(self, end_ned) -> None:
        """The leg after this one (AC_WPNav's set_wp_destination_next): blend into it."""
        self.next_end = tuple(end_ned)
        self._n = (0.0, 0.0, 0.0)
        self._blending = False

    def start(self, end_ned) -> None:
        """A new leg from the present position target to `end_ned` (WP_YAW_BEHAVIOR 1 faces it)."""
        c = self.c
        start = tuple(c.pos_target_ned)
        carried = self._blending and self.leg is not None and self.next_end == tuple(end_ned)
        if carried:  # the blended next leg becomes this one, with its progress
            start = self.leg[1]
            self._s, self._v, self._a = self._n
        else:
            self._s = self._v = self._a = 0.0
        self.leg = (start, tuple(end_ned))
        self.next_end = None
        self._blending = False
        if c.params["WP_YAW_BEHAVIOR"] == 1:
            dn, de = end_ned[0] - start[0], end_ned[1] - start[1]
            if math.hypot(dn, de) > 2.0:
                c.yaw_t = math.atan2(de, dn)

    def distance_to_end(self) -> float:
        if self.leg is None:
            return 0.0
        end, p = self.leg[1], self.c.est.pos_ned_m
        return math.sqrt((end[0] - p[0]) ** 2 + (end[1] - p[1]) ** 2 + (end[2] - p[2]) ** 2)

    def fly(self, dt_s: float) -> bool:
        """Move the target along the current leg and fly to it; True once the target is at
        the end. Without a leg, hold the current target."""
        c = self.c
        if self.leg is None:
            c.hold_on_ground_or_position(dt_s)
            return True
        (sn, se, sd), (en, ee, ed) = self.leg
        dn, de, dd = en - sn, ee - se, ed - sd
        length = math.sqrt(dn * dn + de * de + dd * dd)
        p = c.params
        if length < 1e-3:
            c.pos_target_ned = [en, ee, ed]
            c.fly_to_target(dt_s)
            c.climb_to(ed, dt_s)
            return True
        un, ue, ud = dn / length, de / length, dd / length
        ahead_ok = c.distance_from_target() <= 4.0  # the target may not run far ahead of the vehicle
        s, v, a, braking = _profile_step(p, (un, ue, ud), length, self._s, self._v, self._a, c, dt_s, ahead_ok)
        self._s, self._v, self._a = s, v, a
        tn, te, td = sn + un * s, se + ue * s, sd + ud * s
        vel = [un * v, ue * v, ud * v]
        acc = [un * a, ue * a]
        if self.next_end is not None and (braking or self._blending):
            self._blending = True
            (xn, xe, xd), (yn, ye, yd) = self.leg[1], self.next_end
            m = math.sqrt((yn - xn) ** 2 + (ye - xe) ** 2 + (yd - xd) ** 2)
            if m > 1e-3:
                u2 = ((yn - xn) / m, (ye - xe) / m, (yd - xd) / m)
                s2, v2, a2, _b = _profile_step(p, u2, m, *self._n, c, dt_s, ahead_ok)
                self._n = (s2, v2, a2)
                tn, te, td = tn + u2[0] * s2, te + u2[1] * s2, td + u2[2] * s2
                vel = [vel[0] + u2[0] * v2, vel[1] + u2[1] * v2, vel[2] + u2[2] * v2]
                acc = [acc[0] + u2[0] * a2, acc[1] + u2[1] * a2]
        c.pos_target_ned = [tn, te, td]
        c.fly_to_target(dt_s, vel_ff=(vel[0], vel[1]), accel_ff=(acc[0], acc[1]))
        c.climb_to(td, dt_s, vel_ff_d=vel[2])
        return s >= length


def _profile_step(p, u, length, s, v, a, c, dt_s, ahead_ok):
    """One step of the jerk-limited bang-bang profile along a leg of `length` m in direction u:
    brake when the remaining distance is what a jerk-limited stop from (v, a) needs, else
    accelerate towards the leg speed. Returns (s, v, a, braking)."""
    speed = c.speed_override_mps or p["WPNAV_SPEED"] / 100.0
    # vertical component within the climb/descent limits
    ud = u[2]
    vlim = (p["WPNAV_SPEED_UP"] if ud < 0 else p["WPNAV_SPEED_DN"]) / 100.0
    if abs(ud) > 1e-6:
        speed = min(speed, vlim / abs(ud))
    acc = p["WPNAV_ACCEL"] / 100.0
    jerk = p["WPNAV_JERK"]
    remaining = length - s
    braking = remaining <= stopping_distance(v, a, acc, jerk) + v * dt_s
    if braking:
        a_want = -acc
    else:
        a_want = max(-acc, min(acc, (speed - v) * LEG_SPEED_GAIN))
    if not ahead_ok and a_want > 0.0:
        a_want = min(a_want, 0.0)
    a = min(a_want, a + jerk * dt_s) if a_want > a else max(a_want, a - jerk * dt_s)
    v += a * dt_s
    if v <= 0.0:
        # stopped: creep the rest of the way at the final-approach speed
        v, a = (min(0.5, remaining / max(dt_s, 1e-6)) if remaining > 1e-3 else 0.0), 0.0
    v = min(v, speed)
    s = min(length, s + v * dt_s)
    if s >= length:
        v = a = 0.0
    return s, v, a, braking


def stopping_distance(v: float, a: float, a_max: float, jerk: float) -> float:
    """Distance to stop from speed v and acceleration a with |accel| <= a_max and |jerk| <=
    jerk: ramp to -a_max, hold it, ramp back to zero (the classic S-curve stop)."""
    if v <= 0.0:
        return 0.0
    t1 = max(0.0, (a + a_max) / jerk)  # a -> -a_max
    v1 = v + a * t1 - 0.5 * jerk * t1 * t1
    d1 = v * t1 + 0.5 * a * t1 * t1 - jerk * t1**3 / 6.0
    v_tail = 0.5 * a_max * a_max / jerk  # speed shed while ramping -a_max -> 0
    if v1 <= v_tail:
        # no room to hold full deceleration: approximate the rest as a jerk-out from v1
        return max(0.0, d1) + max(v1, 0.0) * (a_max / jerk) * 2.0 / 3.0
    d2 = (v1 * v1 - v_tail * v_tail) / (2.0 * a_max)
    d3 = v_tail * (a_max / jerk) * 2.0 / 3.0
    return d1 + d2 + d3
