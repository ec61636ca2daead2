"""Flight modes with ArduCopter numbers. A mode turns pilot input, GUIDED targets or the
mission into position/attitude targets on the Copter; the Copter runs the controllers."""
from __future__ import annotations

from typing import TYPE_CHECKING

from autopilot import mission as mi
from autopilot.stack import CTRL_ALL, CTRL_ATTITUDE, CTRL_RATE, CTRL_YAW, CTRL_Z, Mode, ModeRefused  # noqa: F401

if TYPE_CHECKING:
    from autopilot.copter import Copter

STABILIZE, ALT_HOLD, AUTO, GUIDED, LOITER, RTL, LAND = 0, 2, 3, 4, 5, 6, 9


class Stabilize(Mode):
    number, name, pilot_mode = STABILIZE, "STABILIZE", True

    def run(self, c: Copter, dt_s: float) -> None:
        roll, pitch, yaw_rate = c.pilot_lean_and_yaw_rate()
        c.hold_yaw_with_rate(yaw_rate, dt_s)
        c.set_attitude_target(roll, pitch)
        c.throttle_direct(c.pilot_throttle_curve())


class AltHold(Mode):
    number, name, pilot_mode = ALT_HOLD, "ALT_HOLD", True
    control_bits = CTRL_RATE | CTRL_ATTITUDE | CTRL_YAW | CTRL_Z     # ArduCopter: altitude, no XY

    def enter(self, c: Copter) -> None:
        c.hold_current_altitude()

    def run(self, c: Copter, dt_s: float) -> None:
        roll, pitch, yaw_rate = c.pilot_lean_and_yaw_rate()
        c.hold_yaw_with_rate(yaw_rate, dt_s)
        c.set_attitude_target(roll, pitch)
        c.climb_at(c.pilot_climb_rate(), dt_s)


class Loiter(Mode):
    number, name, pilot_mode, needs_position, guided_flag = LOITER, "LOITER", True, True, True

    def enter(self, c: Copter) -> None:
        c.hold_current_position()

    def run(self, c: Copter, dt_s: float) -> None:
        vn, ve, yaw_rate = c.pilot_velocity_and_yaw_rate()
        c.hold_yaw_with_rate(yaw_rate, dt_s)
        c.move_position_target(vn, ve, dt_s)
        c.fly_to_target(dt_s)
        c.climb_at(c.pilot_climb_rate(), dt_s)


class Guided(Mode):
    number, name, needs_position, guided_flag = GUIDED, "GUIDED", True, True

    def enter(self, c: Copter) -> None:
        c.guided_velocity = None
        c.hold_current_position()

    def run(self, c: Copter, dt_s: float) -> None:
        if c.takeoff_run(dt_s):
            return
        gv = c.guided_velocity
        if gv is not None and c.now_us - c.guided_velocity_us > 3_000_000:
            c.guided_velocity = None           # velocity commands time out after 3 s, as ArduCopter
            c.hold_current_position()
            gv = None
        if gv is not None:
            c.move_position_target(gv[0], gv[1], dt_s, tracking=True)
            c.fly_to_target(dt_s, vel_ff=(gv[0], gv[1]))
            c.climb_at(-gv[2], dt_s)
        elif c.has_leg():
            c.fly_leg(dt_s)
        else:
            ff = c.guided_pos_ff
            if c.now_us - c.guided_pos_ff_us > 1_000_000:
                ff = (0.0, 0.0, 0.0)           # a stale trajectory point: hold it, no feed-forward
            c.fly_to_target(dt_s, vel_ff=(ff[0], ff[1]), speed_max=c.params["WPNAV_SPEED"] / 100.0)
            c.climb_to(c.pos_target_ned[2], dt_s, vel_ff_d=ff[2])


class Auto(Mode):
    number, name, needs_position, guided_flag = AUTO, "AUTO", True, True

    def enter(self, c: Copter) -> None:
        if not c.mission_items[1:]:
            raise ModeRefused("Mode change to AUTO failed: no mission")
        c.hold_current_position()
        c.auto.started = False
        if c.armed and not c.landed:
            c.auto.start(c)

    def run(self, c: Copter, dt_s: float) -> None:
        if not c.auto.started:
            c.hold_on_ground_or_position(dt_s)
            return
        c.auto.run(c, dt_s)


class Rtl(Mode):
    number, name, needs_position, guided_flag, armable = RTL, "RTL", True, True, False

    def enter(self, c: Copter) -> None:
        if c.landed:
            raise ModeRefused("Mode change to RTL failed: landed")
        c.rtl.start(c)

    def run(self, c: Copter, dt_s: float) -> None:
        c.rtl.run(c, dt_s)


class Land(Mode):
    number, name, armable = LAND, "LAND", False
    control_bits = CTRL_ALL              # ArduCopter lists LAND with the position modes

    def enter(self, c: Copter) -> None:
        c.land_start()

    def run(self, c: Copter, dt_s: float) -> None:
        c.land_run(dt_s)


MODES: dict[int, type[Mode]] = {m.number: m for m in (Stabilize, AltHold, Auto, Guided, Loiter, Rtl, Land)}


class RtlController:
    """Climb to RTL_ALT, fly home, loiter RTL_LOIT_TIME, then land (or hold RTL_ALT_FINAL)."""

    def __init__(self) -> None:
        self.stage = "climb"
        self.timer_s = 0.0

    def start(self, c: Copter) -> None:
        p = c.params
        self.stage = "climb"
        self.timer_s = 0.0
        alt = max(p["RTL_ALT"] / 100.0, c.alt_above_home_m())
        self.return_alt_m = alt
        c.hold_current_position()
        c.pos_target_ned[2] = c.home_ned()[2] - alt

    def run(self, c: Copter, dt_s: float) -> None:
        p = c.params
        home = c.home_ned()
        if self.stage == "climb":
            c.fly_to_target(dt_s)
            c.climb_to(c.pos_target_ned[2], dt_s)
            if abs(c.est.pos_ned_m[2] - c.pos_target_ned[2]) < 0.5:
                self.stage = "return"
                c.start_leg((home[0], home[1], home[2] - self.return_alt_m))
        elif self.stage == "return":
            if c.fly_leg(dt_s):
                self.stage = "loiter"
        elif self.stage == "loiter":
            c.fly_leg(dt_s)
            self.timer_s += dt_s
            if self.timer_s * 1000.0 >= p["RTL_LOIT_TIME"]:
                final = p["RTL_ALT_FINAL"] / 100.0
                if final > 0:
                    self.stage = "final"
                    c.start_leg((home[0], home[1], home[2] - final))
                else:
                    self.stage = "land"
                    c.land_start()
        elif self.stage == "final":
            c.fly_leg(dt_s)
        else:
            c.land_run(dt_s)


class AutoController:
    """Runs the mission: one navigation command at a time, DO commands as they come."""

    def __init__(self) -> None:
        self.started = False
        self.index = 0
        self.stage = ""
        self.timer_s = 0.0
        self.done = False
        self.jump_counts: dict[int, int] = {}

    def start(self, c: Copter) -> None:
        self.started = True
        self.done = False
        self.jump_counts = {}
        first = c.mission_current if c.mission_current >= 1 else 1
        self.begin(c, first)

    def begin(self, c: Copter, index: int) -> None:
        """Start item `index`, running DO items until a NAV item (or the end) is reached."""
        items = c.mission_items
        while 1 <= index < len(items):
            item = items[index]
            if item.command in mi.NAV_COMMANDS:
                break
            index = self._do_command(c, item)
        self.index = index
        if index >= len(items) or index < 1:
            self._finish(c)
            return
        c.set_mission_current(index)
        self._start_nav(c, items[index])

    def _do_command(self, c: Copter, item: mi.MissionItem) -> int:
        if item.command == mi.DO_CHANGE_SPEED:
            if item.param2 > 0:
                c.set_speed_override(item.param2)
        elif item.command == mi.DO_SET_HOME:
            c.set_home_from_item(item)
        elif item.command == mi.DO_JUMP:
            target, repeat = int(item.param1), int(item.param2)
            done = self.jump_counts.get(item.seq, 0)
            if repeat < 0 or done < repeat:
                self.jump_counts[item.seq] = done + 1
                return target
        return item.seq + 1

    def _finish(self, c: Copter) -> None:
        if not self.done:
            self.done = True
            c.say(6, "Mission complete")
        self.index = len(c.mission_items)
        c.hold_current_position()

    def _start_nav(self, c: Copter, item: mi.MissionItem) -> None:
        self.timer_s = 0.0
        cmd = item.command
        if cmd == mi.NAV_TAKEOFF:
            self.stage = "takeoff"
            c.takeoff_start(max(item.alt_m, 1.0) if item.frame in mi.RELATIVE_FRAMES
                            else max(item.alt_m - c.home[2], 1.0))
        elif cmd == mi.NAV_RETURN_TO_LAUNCH:
            self.stage = "rtl"
            c.rtl.start(c)
        elif cmd == mi.NAV_LAND:
            if item.has_position:
                self.stage = "land_approach"
                c.start_leg(c.item_target_ned(item, keep_alt=True))
            else:
                self.stage = "land"
                c.land_start()
        else:
            self.stage = "leg"
            c.start_leg(c.item_target_ned(item))

    def run(self, c: Copter, dt_s: float) -> None:
        items = c.mission_items
        if self.done or self.index >= len(items):
            c.fly_leg(dt_s)
            return
        item = items[self.index]
        if self.stage == "takeoff":
            if not c.takeoff_run(dt_s):
                self._reached(c, item)
        elif self.stage == "rtl":
            c.rtl.run(c, dt_s)
        elif self.stage == "land_approach":
            if c.fly_leg(dt_s):
                self.stage = "land"
                c.land_start()
        elif self.stage == "land":
            c.land_run(dt_s)
        elif self.stage == "leg":
            arrived = c.fly_leg(dt_s)
            radius = item.param2 if item.command == mi.NAV_WAYPOINT and item.param2 > 0 \
                else c.params["WPNAV_RADIUS"] / 100.0
            if arrived and c.distance_to_leg_end() <= radius:
                if item.command == mi.NAV_LOITER_UNLIM:
                    return
                self.stage = "hold"
                self.timer_s = 0.0
        elif self.stage == "hold":
            c.fly_leg(dt_s)
            self.timer_s += dt_s
            if self.timer_s >= item.param1:
                self._reached(c, item)

    def _reached(self, c: Copter, item: mi.MissionItem) -> None:
        c.mission_item_reached(item.seq)
        self.begin(c, item.seq + 1)

    def on_landed(self, c: Copter) -> None:
        """A NAV_LAND (or RTL) item finished with the touchdown."""
        if self.index < len(c.mission_items):
            item = c.mission_items[self.index]
            if item.command in (mi.NAV_LAND, mi.NAV_RETURN_TO_LAUNCH):
                c.mission_item_reached(item.seq)
                self.done = True
                c.say(6, "Mission complete")

