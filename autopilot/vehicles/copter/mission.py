"""The quadcopter's mission callbacks (ArduCopter's mode_auto verify/start split): how each NAV
command is started and verified and what the DO commands do; the shared MissionEngine
(autopilot.mission) runs the list, DO_JUMP and the reporting."""
from __future__ import annotations

from autopilot import mission as mi
from autopilot.mission import REACHED, RUNNING


class CopterMission(mi.MissionCommands):
    """TAKEOFF climbs; WAYPOINT / LOITER_TIME fly a leg, then hold param1 s (a WAYPOINT's
    param2 > 0 is its acceptance radius, else WPNAV_RADIUS); LOITER_UNLIM holds at its point;
    LAND (at its position, if it has one) and RTL end the mission at the touchdown."""

    def __init__(self, stack) -> None:
        super().__init__(stack)
        self.stage = ""
        self.timer_s = 0.0

    # -- NAV: start --------------------------------------------------------------------------
    def start_takeoff(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.timer_s = 0.0
        self.stage = "takeoff"
        c.takeoff_start(max(item.alt_m, 1.0) if item.frame in mi.RELATIVE_FRAMES
                        else max(item.alt_m - c.home[2], 1.0))

    def start_return_to_launch(self, item: mi.MissionItem) -> None:
        self.timer_s = 0.0
        self.stage = "rtl"
        self.stack.rtl.start(self.stack)

    def start_land(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.timer_s = 0.0
        if item.has_position:
            self.stage = "land_approach"
            c.wpnav.start(c.item_target_ned(item, keep_alt=True))
        else:
            self.stage = "land"
            c.land_start()

    def start_waypoint(self, item: mi.MissionItem) -> None:
        self.timer_s = 0.0
        self.stage = "leg"
        self.stack.wpnav.start(self.stack.item_target_ned(item))

    start_loiter_time = start_loiter_unlim = start_waypoint

    # -- NAV: verify -------------------------------------------------------------------------
    def verify_takeoff(self, item: mi.MissionItem, dt_s: float) -> int:
        return RUNNING if self.stack.takeoff_run(dt_s) else REACHED

    def verify_return_to_launch(self, item: mi.MissionItem, dt_s: float) -> int:
        self.stack.rtl.run(self.stack, dt_s)
        return RUNNING                        # ends at the touchdown (on_landed)

    def verify_land(self, item: mi.MissionItem, dt_s: float) -> int:
        c = self.stack
        if self.stage == "land_approach":
            if c.wpnav.fly(dt_s):
                self.stage = "land"
                c.land_start()
        else:
            c.land_run(dt_s)
        return RUNNING                        # ends at the touchdown (on_landed)

    def verify_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        c = self.stack
        if self.stage == "leg":
            arrived = c.wpnav.fly(dt_s)
            radius = item.param2 if item.command == mi.NAV_WAYPOINT and item.param2 > 0 \
                else c.params["WPNAV_RADIUS"] / 100.0
            if arrived and c.wpnav.distance_to_end() <= radius:
                if item.command == mi.NAV_LOITER_UNLIM:
                    return RUNNING
                self.stage = "hold"
                self.timer_s = 0.0
            return RUNNING
        c.wpnav.fly(dt_s)
        self.timer_s += dt_s
        return REACHED if self.timer_s >= item.param1 else RUNNING

    verify_loiter_time = verify_loiter_unlim = verify_waypoint

    def on_landed(self) -> None:
        """The touchdown ends a LAND or RTL item."""
        item = self.engine.current_item()
        if item is not None and item.command in (mi.NAV_LAND, mi.NAV_RETURN_TO_LAUNCH):
            self.engine.finish_current()

    def complete(self, last: mi.MissionItem | None, announce: bool) -> None:
        if announce:
            self.stack.say(6, "Mission complete")
        if last is None:
            self.stack.hold_current_position()

    def idle(self, dt_s: float) -> None:
        self.stack.wpnav.fly(dt_s)
