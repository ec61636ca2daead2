"""The airship's mission callbacks: every NAV item is an altitude target at an along-track
position (guidance.project); the shared MissionEngine (autopilot.mission) runs the list."""

from __future__ import annotations

from autopilot import mission as mi
from autopilot.mission import FINISHED, REACHED, RUNNING
from autopilot.stack import INFO
from autopilot.vehicles.airship.guidance import project
from autopilot.vehicles.airship.modes import LAND

TAKEOFF_DONE_M = 0.5


class AirshipMission(mi.MissionCommands):
    """Each NAV item ramps the altitude reference to its altitude at ASHIP_CLIMB. WAYPOINT:
    reached within WP_RADIUS of its along-track position (or past it). TAKEOFF: climb, reached
    within 0.5 m. LOITER_TIME: hold the altitude for param1 s (after its position).
    LOITER_UNLIM: hold for ever. LAND: at its position (or at once) the mission ends in LAND
    mode. DO_CHANGE_SPEED acts at once (param2 <= 0: back to ASHIP_SPEED). After the last item
    the airship holds its altitude."""

    def __init__(self, stack) -> None:
        super().__init__(stack)
        self.item = None  # the current NAV item projected onto the track
        self.timer_s = 0.0

    def start(self, item: mi.MissionItem) -> None:
        s = self.stack
        self.item = project(item, s.track, s.home_alt_msl())
        self.timer_s = 0.0
        if self.item.alt_m is not None:
            s.climb_to(self.item.alt_m, s.params["ASHIP_CLIMB"])

    def _at_position(self) -> bool:
        it = self.item
        return it.along_m is None or self.stack.along_track_m() >= it.along_m - self.stack.params["WP_RADIUS"]

    def verify_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        return REACHED if self._at_position() else RUNNING

    def verify_takeoff(self, item: mi.MissionItem, dt_s: float) -> int:
        s = self.stack
        return REACHED if s.alt_ref.arrived and abs(s.long.h_m - self.item.alt_m) < TAKEOFF_DONE_M else RUNNING

    def verify_loiter_time(self, item: mi.MissionItem, dt_s: float) -> int:
        if self._at_position():
            self.timer_s += dt_s
            if self.timer_s >= item.param1:
                return REACHED
        return RUNNING

    def verify_land(self, item: mi.MissionItem, dt_s: float) -> int:
        return FINISHED if self._at_position() else RUNNING

    def verify_loiter_unlim(self, item: mi.MissionItem, dt_s: float) -> int:
        return RUNNING  # hold until the GCS changes something

    verify_return_to_launch = verify_loiter_unlim  # refused at upload (the track has no way back)

    def do_change_speed(self, item: mi.MissionItem) -> None:
        self.stack.set_speed_override(item.param2 if item.param2 > 0 else -1.0)

    def do_set_home(self, item: mi.MissionItem) -> None:
        self.stack.set_home_from_item(item)

    def complete(self, last: mi.MissionItem | None, announce: bool) -> None:
        if announce:
            self.stack.say(INFO, "Mission complete")
        self.item = None
        if last is not None and last.command == mi.NAV_LAND:
            self.stack.set_mode(LAND)
