"""The 747's mission callbacks; the shared MissionEngine (autopilot.mission) runs the list."""

from __future__ import annotations

import math

from autopilot import mission as mi
from autopilot.mission import FINISHED, REACHED, RUNNING
from autopilot.stack import INFO


class B747Mission(mi.MissionCommands):
    """NAV_WAYPOINT legs by L1 (reached inside WP_RADIUS, or the item's own acceptance radius if
    larger, or past the finish line through the waypoint at right angles to the leg; a leg starts
    at the waypoint reached before it, else where the aircraft is), NAV_LOITER_UNLIM circles its
    point, NAV_RETURN_TO_LAUNCH and the end of the mission switch to RTL ("Mission complete,
    changing mode to RTL", as ArduPlane). DO_SET_HOME moves home. TAKEOFF, LAND, LOITER_TIME,
    DO_JUMP and DO_CHANGE_SPEED are refused at upload (B747Stack.validate_item)."""

    def __init__(self, stack) -> None:
        super().__init__(stack)
        self.prev: tuple[float, float] = (0.0, 0.0)

    def start(self, item: mi.MissionItem) -> None:
        if self.engine.prev_nav is None:
            self.prev = self.stack.nav.pos_ne_m

    def verify_return_to_launch(self, item: mi.MissionItem, dt_s: float) -> int:
        return FINISHED

    def verify_loiter_unlim(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        target = s.item_ne(item)
        s.pos_target_ned = [target[0], target[1], 0.0]
        s.fly_circle(target)
        return RUNNING

    def verify_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        target = s.item_ne(item)
        res = s.fly_leg(self.prev, target)
        dist = math.hypot(target[0] - s.nav.pos_ne_m[0], target[1] - s.nav.pos_ne_m[1])
        if dist < max(s.params["WP_RADIUS"], item.param2) or res.along_m >= res.leg_m:
            self.prev = target
            return REACHED
        return RUNNING

    def complete(self, last: mi.MissionItem | None, announce: bool) -> None:
        if last is None:
            self.stack.say(INFO, "Mission complete, changing mode to RTL")
        self.stack.set_role("RTL")
