"""DORA's mission callbacks; the shared MissionEngine (autopilot.mission) runs the list."""

from __future__ import annotations

from autopilot import mission as mi
from autopilot.mission import FINISHED, REACHED, RUNNING
from autopilot.stack import INFO


class DoraMission(mi.MissionCommands):
    """NAV_WAYPOINT / NAV_LOITER_TIME fly to the point and hold param1 s there;
    NAV_LOITER_UNLIM holds; NAV_TAKEOFF climbs where it is; NAV_LAND goes there and lands;
    NAV_RETURN_TO_LAUNCH flies RTL; DO_CHANGE_SPEED and DO_SET_HOME as ArduPilot."""

    def __init__(self, stack) -> None:
        super().__init__(stack)
        self.stage = ""
        self.timer_s = 0.0

    def start_takeoff(self, item: mi.MissionItem) -> None:
        self.timer_s = 0.0
        self.stage = "climb"
        self.stack.alt_target_m = self.stack.item_height_m(item)

    def start_return_to_launch(self, item: mi.MissionItem) -> None:
        self.timer_s = 0.0
        self.stage = "rtl"
        self.stack.rtl_start()

    def start_land(self, item: mi.MissionItem) -> None:
        s = self.stack
        self.timer_s = 0.0
        self.stage = "land_approach" if item.has_position else "land"
        if item.has_position:
            n, e = s.item_ne(item)
            s.start_leg(n, e, s.height_m())
        else:
            s.land_start()

    def start_waypoint(self, item: mi.MissionItem) -> None:
        s = self.stack
        self.timer_s = 0.0
        self.stage = "leg"
        n, e = s.item_ne(item)
        s.start_leg(n, e, s.item_height_m(item))

    start_loiter_time = start_loiter_unlim = start_waypoint

    def verify_takeoff(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        s.fly_leg(dt_s)
        return REACHED if abs(s.height_m() - s.alt_target_m) < 1.0 else RUNNING

    def verify_return_to_launch(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        s.rtl_run(dt_s)
        return FINISHED if s.landed and not s.armed else RUNNING

    def verify_land(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        if self.stage == "land_approach":
            if s.fly_leg(dt_s):
                self.stage = "land"
                s.land_start()
            return RUNNING
        s.land_run(dt_s)
        return FINISHED if s.landed else RUNNING

    def verify_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        if self.stage == "leg":
            if s.fly_leg(dt_s) and item.command != mi.NAV_LOITER_UNLIM:
                self.stage = "hold"
            return RUNNING
        s.fly_leg(dt_s)
        self.timer_s += dt_s
        return REACHED if self.timer_s >= item.param1 else RUNNING

    verify_loiter_time = verify_loiter_unlim = verify_waypoint

    def complete(self, last: mi.MissionItem | None, announce: bool) -> None:
        if announce:
            self.stack.say(INFO, "Mission complete")
        if last is None:
            self.stack.hold_here()

    def idle(self, dt_s: float) -> None:
        self.stack.fly_leg(dt_s)
