"""The 747's modes with ArduPlane numbers: MANUAL passes the sticks to the surfaces, the others
set a yaw-rate demand for the lateral law. The AUTO mission's callbacks are in mission.py."""

from __future__ import annotations

import math

from autopilot import mission as mi
from autopilot.frames import wrap_pi
from autopilot.stack import CTRL_ATTITUDE, CTRL_RATE, Mode, ModeRefused
from autopilot.vehicles.b747 import guidance

NAV_ITEMS = {mi.NAV_WAYPOINT, mi.NAV_LOITER_UNLIM, mi.NAV_LOITER_TIME, mi.NAV_RETURN_TO_LAUNCH}
AUTO_NAV_ITEMS = NAV_ITEMS | {18, 31}  # NAV_LOITER_TURNS, NAV_LOITER_TO_ALT


def _stick(pwm: int) -> float:
    """-1..1 from a PWM value, with ArduPilot's usual +-30 us dead zone."""
    d = pwm - 1500
    if abs(d) < 30:
        return 0.0
    return max(-1.0, min(1.0, d / 500.0))


class Manual(Mode):
    number, name, pilot_mode = 0, "MANUAL", True
    control_bits = 0  # ArduPlane MANUAL: no controller enabled

    def run(self, s, dt: float) -> None:
        # roll stick right -> positive aileron (rolls right); right pedal -> negative rudder
        # (yaws right: B(3,2) < 0 in the seed's sign convention)
        s.manual_surfaces = (_stick(s.rc[0]) * s.u_max[0], -_stick(s.rc[3]) * s.u_max[1])


class Fbwa(Mode):
    """Roll hold: bank = roll stick x ROLL_LIMIT_DEG, wings level with the stick centred or no RC."""

    number, name = 5, "FBWA"
    control_bits = CTRL_RATE | CTRL_ATTITUDE  # ArduPlane FBWA/FBWB/CRUISE

    def run(self, s, dt: float) -> None:
        stick = _stick(s.rc[0]) if s.rc_fresh() else 0.0
        phi = stick * math.radians(s.params["ROLL_LIMIT_DEG"])
        s.r_ref = s.ctl.rate_for_phi(phi)


class Cruise(Mode):
    """Heading hold on `yaw_t` (set at entry to the current heading; MAV_CMD_CONDITION_YAW or
    the roll stick, at 3 deg/s per full stick, move it)."""

    number, name = 7, "CRUISE"
    control_bits = CTRL_RATE | CTRL_ATTITUDE

    def enter(self, s) -> None:
        s.yaw_t = s.nav.heading_rad

    def run(self, s, dt: float) -> None:
        if s.rc_fresh():
            s.yaw_t = wrap_pi(s.yaw_t + _stick(s.rc[0]) * math.radians(3.0) * dt)
        s.r_ref = guidance.heading_hold(s.yaw_t, s.nav.heading_rad, s.heading_gain(), s.r_max())


class Loiter(Mode):
    """Circle (WP_LOITER_RAD, clockwise) around the position where the mode was entered."""

    number, name, needs_position, guided_flag = 12, "LOITER", True, True  # ArduPlane sets GUIDED_ENABLED

    def enter(self, s) -> None:
        s.loiter_centre = s.nav.pos_ne_m

    def run(self, s, dt: float) -> None:
        s.fly_circle(s.loiter_centre)


class Rtl(Mode):
    """Fly to the nearest rally point (RALLY_LIMIT_KM) or home and circle there (ArduPlane)."""

    number, name, needs_position, guided_flag = 11, "RTL", True, True

    def enter(self, s) -> None:
        g = s.geofencing
        s.rtl_centre = g.return_target().ne_m if g is not None and g.rally_items else s.home_ne()

    def run(self, s, dt: float) -> None:
        s.fly_circle(getattr(s, "rtl_centre", None) or s.home_ne())


class Guided(Mode):
    """Fly to the guided target (DO_REPOSITION, SET_POSITION_TARGET_GLOBAL_INT) and circle it;
    with no target, circle where the mode was entered."""

    number, name, needs_position, guided_flag = 15, "GUIDED", True, True

    def enter(self, s) -> None:
        s.guided_target = s.nav.pos_ne_m

    def run(self, s, dt: float) -> None:
        s.fly_circle(s.guided_target)


class Auto(Mode):
    number, name, needs_position, guided_flag = 10, "AUTO", True, True

    def enter(self, s) -> None:
        if not any(it.command in AUTO_NAV_ITEMS for it in s.mission_items[1:]):
            raise ModeRefused("Mode change failed: AUTO needs a mission with waypoints")
        s.auto.start()

    def run(self, s, dt: float) -> None:
        s.auto.update(dt)


MODES = {c.number: c for c in (Manual, Fbwa, Cruise, Auto, Rtl, Loiter, Guided)}
