"""Outer loops of the 747: heading hold, L1 waypoint tracking and circle (loiter) guidance.
Each returns a yaw-rate demand r_ref (rad/s) for the inner lateral law; in a coordinated turn
at ground speed V the lateral acceleration is V r, so an acceleration demand a maps to a / V.
Positions are north/east metres, angles in rad (heading and course 0 north, clockwise)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.frames import wrap_pi


def clip(v: float, lim: float) -> float:
    return min(max(v, -lim), lim)


def heading_hold(psi_target: float, psi: float, gain_per_s: float, r_max: float) -> float:
    """r_ref = gain * wrap(psi_target - psi), limited to the bank-limited turn rate."""
    return clip(gain_per_s * wrap_pi(psi_target - psi), r_max)


@dataclass(frozen=True)
class L1Gains:
    period_s: float = 120.0  # NAVL1_PERIOD: ArduPlane has 17 s; the 747's inner loops are slower
    damping: float = 0.75  # NAVL1_DAMPING


@dataclass
class L1Result:
    r_ref: float
    crosstrack_m: float
    along_m: float  # distance along the leg from A
    leg_m: float


def l1_waypoint(
    g: L1Gains,
    pos: tuple[float, float],
    vel: tuple[float, float],
    a: tuple[float, float],
    b: tuple[float, float],
    r_max: float,
) -> L1Result:
    """Track the leg A -> B with the L1 law (Park, Deyst, How 2004, as ArduPlane's AP_L1):
    L1 = damping * period * V / pi, a = 4 damping^2 V^2 / L1 * sin(eta), where eta is the angle
    from the velocity to the line towards a reference point L1 ahead on the leg. Before the
    leg starts (behind A by more than L1) it flies to A."""
    vn, ve = vel
    speed = max(math.hypot(vn, ve), 1.0)
    l1 = g.damping * g.period_s * speed / math.pi
    k = 4.0 * g.damping**2
    abn, abe = b[0] - a[0], b[1] - a[1]
    leg = math.hypot(abn, abe)
    if leg < 1e-3:  # degenerate leg: fly at B
        abn, abe, leg = b[0] - pos[0], b[1] - pos[1], max(math.hypot(b[0] - pos[0], b[1] - pos[1]), 1e-3)
    un, ue = abn / leg, abe / leg
    apn, ape = pos[0] - a[0], pos[1] - a[1]
    along = apn * un + ape * ue
    xtrack = un * ape - ue * apn  # positive: right of the leg
    dist_a = math.hypot(apn, ape)
    if dist_a > l1 and along < 0.0 and abs(math.atan2(xtrack, along)) > math.radians(135.0):
        # behind A: head for A first
        eta = wrap_pi(math.atan2(-ape, -apn) - math.atan2(ve, vn))
    else:
        # eta = eta1 (velocity against the leg) + eta2 (the cross-track capture angle)
        v_along = vn * un + ve * ue
        v_cross = un * ve - ue * vn
        eta1 = math.atan2(-v_cross, v_along)
        eta2 = math.asin(clip(-xtrack / l1, 0.7071))
        eta = eta1 + eta2
    eta = clip(wrap_pi(eta), math.pi / 2)  # beyond 90 deg: turn at the limit (AP_L1 does too)
    acc = k * speed * speed / l1 * math.sin(eta)
    return L1Result(clip(acc / speed, r_max), xtrack, along, leg)


def loiter(
    pos: tuple[float, float],
    vel: tuple[float, float],
    centre: tuple[float, float],
    radius_m: float,
    clockwise: bool,
    course_gain_per_s: float,
    r_max: float,
) -> tuple[float, float]:
    """Vector-field circle guidance (Nelson et al., IEEE TCST 2007): the desired course is the
    bearing from the centre plus dir * (pi/2 + atan(2 (d - R) / R)), i.e. straight at the
    centre from far away and tangent on the circle; r_ref = course_gain * course error plus
    the circle's own turn rate V / R near it. Returns (r_ref, distance to the centre)."""
    lam = 1.0 if clockwise else -1.0
    dn, de = pos[0] - centre[0], pos[1] - centre[1]
    d = math.hypot(dn, de)
    gamma = math.atan2(de, dn)
    chi_d = gamma + lam * (math.pi / 2 + math.atan(2.0 * (d - radius_m) / radius_m))
    speed = math.hypot(*vel)
    chi = math.atan2(vel[1], vel[0]) if speed > 1.0 else chi_d
    ff = lam * speed / radius_m if d < 2.0 * radius_m else 0.0
    return clip(course_gain_per_s * wrap_pi(chi_d - chi) + ff, r_max), d
