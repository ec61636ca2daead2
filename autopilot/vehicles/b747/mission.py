"""The 747's mission callbacks; the shared MissionEngine (autopilot.mission) runs the list."""

from __future__ import annotations

import math

from autopilot import mission as mi
from autopilot.frames import wrap_pi
from autopilot.mission import FINISHED, REACHED, RUNNING
from autopilot.stack import INFO

ON_CIRCLE = 1.2  # within this many radii of the centre the aircraft counts as loitering


class B747Mission(mi.MissionCommands):
    """ArduPlane's commands as far as the seed 003 lateral model flies them (commands_logic.cpp):

    - NAV_WAYPOINT legs by L1 (reached inside WP_RADIUS, or the item's own acceptance radius if
      larger, or past the finish line through the waypoint at right angles to the leg; a leg
      starts at the waypoint reached before it, else where the aircraft is);
    - NAV_LOITER_UNLIM circles its point at WP_LOITER_RAD for ever; NAV_LOITER_TIME circles it
      param1 s, counted from reaching the circle; NAV_LOITER_TURNS circles it param1 turns at
      radius abs(param3) (0: WP_LOITER_RAD; negative: counter-clockwise), counted from reaching
      the circle; NAV_LOITER_TO_ALT circles until at the altitude: the lateral model holds its
      altitude (other altitudes are refused at upload), so it is done on reaching the circle;
    - NAV_RETURN_TO_LAUNCH and the end of the mission switch to RTL ("Mission complete,
      changing mode to RTL", as ArduPlane);
    - DO_JUMP (the engine), DO_CHANGE_SPEED to the trim airspeed (others refused at upload),
      DO_SET_HOME, DO_LAND_START as a marker, servo/relay outputs and payload reports.

    TAKEOFF and LAND are refused at upload (B747Stack.validate_item): the model cannot."""

    def __init__(self, stack) -> None:
        super().__init__(stack)
        self.prev: tuple[float, float] = (0.0, 0.0)
        self.on_circle = False
        self.timer_s = 0.0
        self.turned_rad = 0.0
        self._bearing: float | None = None

    def start(self, item: mi.MissionItem) -> None:
        if self.engine.prev_nav is None:
            self.prev = self.stack.nav.pos_ne_m
        self.on_circle = False
        self.timer_s = self.turned_rad = 0.0
        self._bearing = None

    def verify_return_to_launch(self, item: mi.MissionItem, dt_s: float) -> int:
        return FINISHED

    def verify_loiter_unlim(self, item: mi.MissionItem, dt_s: float) -> int:
        self._circle(item)
        return RUNNING

    def _circle(self, item: mi.MissionItem, radius_m: float = 0.0, clockwise: bool = True) -> None:
        """Fly the loiter circle of `item`; track when it is on the circle and how far round."""
        s = self.stack
        centre = s.item_ne(item)
        r = radius_m or s.params["WP_LOITER_RAD"]
        d = s.fly_circle(centre, r, clockwise)
        if not self.on_circle and d < ON_CIRCLE * r:
            self.on_circle = True
        p = s.nav.pos_ne_m
        bearing = math.atan2(p[1] - centre[1], p[0] - centre[0])
        if self.on_circle and self._bearing is not None:
            step = wrap_pi(bearing - self._bearing)
            self.turned_rad += step if clockwise else -step
        self._bearing = bearing
        if self.on_circle:
            self.prev = centre

    def verify_loiter_time(self, item: mi.MissionItem, dt_s: float) -> int:
        self._circle(item)
        if self.on_circle:
            self.timer_s += dt_s
        return REACHED if self.timer_s >= item.param1 else RUNNING

    def verify_loiter_turns(self, item: mi.MissionItem, dt_s: float) -> int:
        self._circle(item, abs(item.param3), item.param3 >= 0)
        return REACHED if self.turned_rad >= 2.0 * math.pi * item.param1 else RUNNING

    def verify_loiter_to_alt(self, item: mi.MissionItem, dt_s: float) -> int:
        self._circle(item, abs(item.param2), item.param2 >= 0)
        return REACHED if self.on_circle else RUNNING

    def verify_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        target = s.item_ne(item)
        res = s.fly_leg(self.prev, target)
        dist = math.hypot(target[0] - s.nav.pos_ne_m[0], target[1] - s.nav.pos_ne_m[1])
        if dist < max(s.params["WP_RADIUS"], item.param2) or res.along_m >= res.leg_m:
            self.prev = target
            return REACHED
        return RUNNING

    def do_change_speed(self, item: mi.MissionItem) -> None:
        """Only the trim airspeed (or no change) passes the upload checks: nothing to do."""

    def do_land_start(self, item: mi.MissionItem) -> None:
        """A marker only: the landing that would follow is refused at upload."""

    def complete(self, last: mi.MissionItem | None, announce: bool) -> None:
        if last is None:
            self.stack.say(INFO, "Mission complete, changing mode to RTL")
        self.stack.set_role("RTL")
