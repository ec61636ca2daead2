"""Airship modes with ArduPilot Blimp numbers (pymavlink mode_mapping_blimp): 0 LAND, 1 MANUAL,
2 VELOCITY, 3 LOITER, 4 RTL, 5 AUTO, 6 HOLD, and the AUTO mission runner.

LOITER holds the cruise speed and an altitude (the one at entry, then the GCS's position or
takeoff targets). AUTO flies the mission as altitude targets at along-track positions. LAND
sinks at LAND_SPEED at cruise speed (the elevator needs airspeed) and cuts the motors below
LAND_ALT_LOW. HOLD stops the motors (Blimp's HOLD: the neutrally buoyant hull floats on).
MANUAL maps the sticks to thrust and elevator. VELOCITY and RTL are refused: they need the
lateral and yaw axes this longitudinal model does not have."""
from __future__ import annotations

from autopilot import mission as mi
from autopilot.airship.guidance import project
from autopilot.stack import INFO, Mode, ModeRefused

LAND, MANUAL, VELOCITY, LOITER, RTL, AUTO, HOLD = 0, 1, 2, 3, 4, 5, 6
TAKEOFF_DONE_M = 0.5


class Land(Mode):
    number, name = LAND, "LAND"

    def enter(self, stack) -> None:
        if stack.armed and not stack.landed:
            stack.say(INFO, "LAND: sinking at LAND_SPEED")

    def run(self, stack, dt_s: float) -> None:
        p = stack.params
        if stack.long.h_m < p["LAND_ALT_LOW"]:
            stack.demand = "idle"
            stack.disarm(force=True, reason="landed")
            return
        stack.climb_to(-1.0, p["LAND_SPEED"])     # below the ground: keep sinking until low
        stack.fly()


class Manual(Mode):
    """Throttle stick (ch3, 1000..2000) -> thrust per motor 0..ASHIP_THR_MAX; pitch stick
    (ch2) forward -> positive elevator (nose down), centre = trim elevator."""
    number, name = MANUAL, "MANUAL"
    pilot_mode = True

    def run(self, stack, dt_s: float) -> None:
        p = stack.params
        if not stack.rc_fresh():
            stack.demand = "idle"
            return
        thr = min(max((stack.rc[2] - 1000) / 1000.0, 0.0), 1.0) * p["ASHIP_THR_MAX"]
        de = stack.trim.elevator_deg + (1500 - stack.rc[1]) / 500.0 * p["ASHIP_ELEV_MAX"]
        stack.direct = (thr, min(max(de, -p["ASHIP_ELEV_MAX"]), p["ASHIP_ELEV_MAX"]))
        stack.demand = "direct"


class Velocity(Mode):
    number, name = VELOCITY, "VELOCITY"

    def enter(self, stack) -> None:
        raise ModeRefused("VELOCITY: the airship has no lateral axes; use LOITER")

    def run(self, stack, dt_s: float) -> None:       # never entered
        stack.demand = "idle"


class Loiter(Mode):
    number, name = LOITER, "LOITER"
    needs_position = True
    guided_flag = False            # ArduPilot Blimp never sets GUIDED_ENABLED in base_mode

    def enter(self, stack) -> None:
        stack.hold_altitude_here()
        stack.speed_target = stack.cruise_speed()

    def run(self, stack, dt_s: float) -> None:
        stack.fly()


class Rtl(Mode):
    number, name = RTL, "RTL"

    def enter(self, stack) -> None:
        raise ModeRefused("RTL: the airship cannot turn back; use LAND")

    def run(self, stack, dt_s: float) -> None:       # never entered
        stack.demand = "idle"


class Auto(Mode):
    number, name = AUTO, "AUTO"
    needs_position = True

    def enter(self, stack) -> None:
        if not stack.mission_items[1:]:
            raise ModeRefused("AUTO: no mission")
        stack.hold_altitude_here()
        if stack.armed:
            stack.auto.start(stack)

    def run(self, stack, dt_s: float) -> None:
        if not stack.auto.started:
            stack.auto.start(stack)
        stack.auto.run(stack, dt_s)
        if stack.mode is self and stack.armed:
            stack.fly()


class Hold(Mode):
    number, name = HOLD, "HOLD"

    def run(self, stack, dt_s: float) -> None:
        stack.demand = "idle"


MODES = {c.number: c for c in (Land, Manual, Velocity, Loiter, Rtl, Auto, Hold)}


class AutoRunner:
    """One navigation item at a time. WAYPOINT: ramp the altitude reference to its altitude at
    ASHIP_CLIMB; reached when the airship is within WP_RADIUS of its along-track position (or
    past it). TAKEOFF: climb, reached within 0.5 m. LOITER_TIME: hold the altitude for param1 s
    (after its position). LOITER_UNLIM: hold forever. LAND: at its position (or at once), LAND
    mode. DO_CHANGE_SPEED acts at once. After the last item the airship holds its altitude."""

    def __init__(self) -> None:
        self.started = False
        self.done = False
        self.index = 0
        self.item = None
        self.timer_s = 0.0
        self.stage = ""

    def start(self, stack) -> None:
        self.started = True
        self.done = False
        first = stack.mission_current if stack.mission_current >= 1 else 1
        self.begin(stack, first)

    def begin(self, stack, index: int) -> None:
        items = stack.mission_items
        while 1 <= index < len(items) and items[index].command not in mi.NAV_COMMANDS:
            item = items[index]
            if item.command == mi.DO_CHANGE_SPEED:
                stack.set_speed_override(item.param2 if item.param2 > 0 else -1.0)
            elif item.command == mi.DO_SET_HOME:
                stack.set_home_from_item(item)
            index += 1
        self.index = index
        if not 1 <= index < len(items):
            self._finish(stack)
            return
        stack.set_mission_current(index)
        self.item = project(items[index], stack.track, stack.home_alt_msl())
        self.timer_s = 0.0
        self.stage = "go"
        if self.item.alt_m is not None:
            stack.climb_to(self.item.alt_m, stack.params["ASHIP_CLIMB"])

    def _finish(self, stack) -> None:
        if not self.done:
            self.done = True
            stack.say(INFO, "Mission complete")
        self.index = len(stack.mission_items)
        self.item = None

    def _next(self, stack) -> None:
        stack.mission_item_reached(self.item.seq)
        self.begin(stack, self.item.seq + 1)

    def run(self, stack, dt_s: float) -> None:
        it = self.item
        if self.done or it is None:
            return
        along = stack.along_track_m()
        at_position = it.along_m is None or along >= it.along_m - stack.params["WP_RADIUS"]
        if it.command == mi.NAV_WAYPOINT:
            if at_position:
                self._next(stack)
        elif it.command == mi.NAV_TAKEOFF:
            if stack.alt_ref.arrived and abs(stack.long.h_m - it.alt_m) < TAKEOFF_DONE_M:
                self._next(stack)
        elif it.command == mi.NAV_LOITER_TIME:
            if at_position:
                self.timer_s += dt_s
                if self.timer_s >= it.param1:
                    self._next(stack)
        elif it.command == mi.NAV_LAND:
            if at_position:
                stack.mission_item_reached(it.seq)
                self._finish(stack)
                stack.set_mode(LAND)
        # NAV_LOITER_UNLIM: hold until the GCS changes something
