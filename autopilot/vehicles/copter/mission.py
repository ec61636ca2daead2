"""The copter's AUTO mission runner: ArduCopter's command set on AP_Mission's sequencing.

Sequencing (AP_Mission::update / advance_current_nav_cmd, read not copied): one NAV item runs
at a time. When it completes, the items up to the next NAV item (the "gap") run while that next
NAV item flies: DO items at once, one after the other; a CONDITION item holds back the rest of
the gap until it is true (CONDITION_DELAY s elapsed, CONDITION_DISTANCE m from the NAV target,
CONDITION_YAW heading reached). When the NAV item completes first, what is left of its gap is
dropped. DO_JUMP is followed while looking for the next NAV item, `repeat` times (-1 for ever).

What each command does on the copter is `autopilot.mission_commands.COPTER` (and the README).
Geometry comes from `autopilot.nav_paths`; outputs from the stack's servo/relay and fence parts.
"""
from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot import nav_paths as npth
from autopilot.frames import geodetic_to_ne

if TYPE_CHECKING:
    from autopilot.vehicles.copter.stack import Copter

INFO, NOTICE, WARNING = 6, 5, 4
SPLINE_LAT_ACCEL = 2.5      # m/s^2 allowed on spline curves
DEFAULT_YAW_RATE_DPS = 30.0
WAYPOINT_KINDS = (mc.NAV_WAYPOINT, mc.NAV_SPLINE_WAYPOINT)


class AutoController:
    """Runs the mission: one NAV item at a time, its gap of DO/CONDITION items alongside."""

    def __init__(self) -> None:
        self.started = False
        self.index = 0
        self.stage = ""
        self.timer_s = 0.0
        self.done = False
        self.paused = False
        self.jump_counts: dict[int, int] = {}
        self.gap: deque[int] = deque()
        self.cond: tuple[mi.MissionItem, object] | None = None
        self.roi_ne: tuple[float, float] | None = None
        self.fixed_yaw: npth.YawSlew | None = None
        self.guided_limits: tuple[float, float, float, float] | None = None
        self._tracker: npth.PathTracker | None = None
        self._circle: npth.LoiterCircle | None = None
        self._spline_tangent: npth.Vec | None = None
        self._prev_nav: mi.MissionItem | None = None
        self._delay_s = 0.0
        self._nav_target: npth.Vec | None = None
        self._circle_d = 0.0

    # -- sequencing -----------------------------------------------------------------------------
    def start(self, c: Copter) -> None:
        self.started = True
        self.done = False
        self.paused = False
        self.jump_counts = {}
        self.roi_ne = None
        self.fixed_yaw = None
        self._prev_nav = None
        self._spline_tangent = None
        first = c.mission_current if c.mission_current >= 1 else 1
        self.begin(c, first)

    def _next_nav(self, c: Copter, index: int) -> tuple[int, list[int]]:
        """(index of the next NAV item from `index`, following DO_JUMPs; the gap before it)."""
        items = c.mission_items
        gap: list[int] = []
        loops = 0
        while 1 <= index < len(items) and loops < 2 * len(items) + 10:
            loops += 1
            it = items[index]
            if it.command == mc.DO_JUMP:
                target, repeat = int(it.param1), int(it.param2)
                done = self.jump_counts.get(it.seq, 0)
                if (repeat < 0 or done < repeat) and 1 <= target < len(items):
                    self.jump_counts[it.seq] = done + 1
                    index = target
                else:
                    index += 1
                continue
            if mc.kind(it.command) == mc.NAV:
                return index, gap
            gap.append(index)
            index += 1
        return len(items), gap

    def begin(self, c: Copter, index: int) -> None:
        """Start the NAV item at or after `index`; the items passed on the way are its gap."""
        nav, gap = self._next_nav(c, index)
        self.gap = deque(gap)
        self.cond = None
        self.fixed_yaw = None                             # a new NAV item: yaw back to its default
        self._run_gap(c)                                  # DO items before the NAV starts (AP order)
        if nav >= len(c.mission_items):
            self._finish(c)
            return
        self.index = nav
        c.set_mission_current(nav)
        self._start_nav(c, c.mission_items[nav])

    def _run_gap(self, c: Copter) -> None:
        items = c.mission_items
        while self.cond is None and self.gap:
            it = items[self.gap.popleft()]
            if mc.kind(it.command) == mc.CONDITION:
                self.cond = (it, self._start_condition(c, it))
            else:
                self._do(c, it)

    def _finish(self, c: Copter) -> None:
        if not self.done:
            self.done = True
            c.say(INFO, "Mission complete")
        self.index = len(c.mission_items)
        self.roi_ne = None
        c.hold_current_position()

    def _reached(self, c: Copter, item: mi.MissionItem) -> None:
        c.mission_item_reached(item.seq)
        self._prev_nav = item
        self.begin(c, item.seq + 1)

    def on_landed(self, c: Copter) -> None:
        """A NAV_LAND (or RTL) item finished with the touchdown."""
        if self.index < len(c.mission_items):
            item = c.mission_items[self.index]
            if item.command in (mc.NAV_LAND, mc.NAV_RETURN_TO_LAUNCH):
                c.mission_item_reached(item.seq)
                self.done = True
                c.say(INFO, "Mission complete")

    def pause(self, c: Copter, pause: bool) -> tuple[int, str]:
        """MAV_CMD_DO_PAUSE_CONTINUE in AUTO."""
        if pause and not self.paused:
            self.paused = True
            c.hold_current_position()
            return 0, "Paused mission"
        if not pause and self.paused:
            self.paused = False
            if self.index < len(c.mission_items):
                self._start_nav(c, c.mission_items[self.index])
            return 0, "Resuming mission"
        return 0, ""

    def jump_to_landing(self, c: Copter) -> tuple[int, str | None]:
        """MAV_CMD_DO_LAND_START: continue the mission from its first DO_LAND_START item."""
        for it in c.mission_items[1:]:
            if it.command == mc.DO_LAND_START:
                self.started = True
                self.done = False
                self.paused = False
                self.begin(c, it.seq)
                return 0, "Landing sequence start"
        return 4, "Land start: no DO_LAND_START in the mission"

    # -- DO and CONDITION items -------------------------------------------------------------------
    def _do(self, c: Copter, it: mi.MissionItem) -> None:
        cmd = it.command
        text = None
        if cmd == mc.DO_CHANGE_SPEED:
            if it.param2 > 0 and int(it.param1) in (0, 1):
                c.set_speed_override(it.param2)
            elif it.param2 > 0:
                text = "Change speed: climb/descent speed types ignored"
        elif cmd == mc.DO_SET_HOME:
            c.set_home_from_item(it)
        elif cmd in (mc.DO_SET_ROI, mc.DO_SET_ROI_LOCATION):
            if it.has_position and not (cmd == mc.DO_SET_ROI and int(it.param1) == mc.ROI_NONE):
                o = c.est.origin
                self.roi_ne = geodetic_to_ne(o[0], o[1], it.lat_deg, it.lon_deg) if o else None
                self.fixed_yaw = None
            else:
                self.roi_ne = None
        elif cmd == mc.DO_SET_ROI_NONE:
            self.roi_ne = None
        elif cmd == mc.DO_SET_SERVO:
            text = c.do_set_servo(int(it.param1), int(it.param2))[1]
        elif cmd == mc.DO_REPEAT_SERVO:
            text = c.do_repeat_servo(int(it.param1), int(it.param2), int(it.param3), it.param4)[1]
        elif cmd == mc.DO_SET_RELAY:
            text = c.do_set_relay(int(it.param1), int(it.param2))[1]
        elif cmd == mc.DO_REPEAT_RELAY:
            text = c.do_repeat_relay(int(it.param1), int(it.param2), it.param3)[1]
        elif cmd == mc.DO_FENCE_ENABLE:
            text = c.fence_enable(int(it.param1))[1]
        elif cmd == mc.DO_PAUSE_CONTINUE:
            if it.param1 == 0:
                text = self.pause(c, True)[1]
        elif cmd == mc.DO_GUIDED_LIMITS:
            self.guided_limits = (it.param1, it.param2, it.param3, it.param4)
            text = "Guided limits stored"
        elif cmd in mc.PAYLOAD_COMMANDS:
            what = "camera" if cmd in mc.CAMERA_COMMANDS else "mount" if cmd in mc.MOUNT_COMMANDS else "gripper"
            text = f"{mc.NAMES[cmd].removeprefix('MAV_CMD_')}: no {what} fitted"
        if text:
            c.say(INFO, text)

    def _start_condition(self, c: Copter, it: mi.MissionItem):
        if it.command == mc.CONDITION_YAW:
            self.fixed_yaw = npth.YawSlew(c.est.euler_rad[2], it.param1, it.param2, int(it.param3),
                                          it.param4 == 1, DEFAULT_YAW_RATE_DPS)
            self.roi_ne = None
            return self.fixed_yaw
        return c.now_us                                   # CONDITION_DELAY / DISTANCE: the start time

    def _condition_true(self, c: Copter, it: mi.MissionItem, state) -> bool:
        if it.command == mc.CONDITION_DELAY:
            return (c.now_us - state) * 1e-6 >= it.param1
        if it.command == mc.CONDITION_DISTANCE:
            t = self._nav_target
            p = c.est.pos_ned_m
            return t is not None and math.dist((t[0], t[1], t[2]), p) < it.param1
        if it.command == mc.CONDITION_YAW:
            return state.reached(c.est.euler_rad[2])
        return True

    # -- NAV items --------------------------------------------------------------------------------
    def _start_nav(self, c: Copter, item: mi.MissionItem) -> None:
        self.timer_s = 0.0
        self._tracker = None
        self._circle = None
        self._nav_target = None
        cmd = item.command
        if cmd == mc.NAV_TAKEOFF:
            self.stage = "takeoff"
            c.takeoff_start(max(item.alt_m, 1.0) if item.frame in mi.RELATIVE_FRAMES
                            else max(item.alt_m - c.home[2], 1.0))
        elif cmd == mc.NAV_RETURN_TO_LAUNCH:
            self.stage = "rtl"
            c.rtl.start(c)
        elif cmd == mc.NAV_LAND:
            if item.has_position:
                self.stage = "land_approach"
                c.start_leg(c.item_target_ned(item, keep_alt=True))
            else:
                self.stage = "land"
                c.land_start()
        elif cmd == mc.NAV_DELAY:
            self.stage = "delay"
            c.hold_current_position()
            if item.param1 >= 0:
                self._delay_s = item.param1
            else:                                         # a UTC time of day; sim 0 is midnight UTC
                self._delay_s = npth.seconds_until_utc(c.now_us * 1e-6, int(item.param2), int(item.param3),
                                                       int(item.param4))
        elif cmd == mc.NAV_SPLINE_WAYPOINT:
            self._start_spline(c, item)
        elif cmd == mc.NAV_LOITER_TURNS:
            self._start_circle(c, item)
        else:
            self.stage = "leg"
            self._nav_target = c.item_target_ned(item)
            c.start_leg(self._nav_target)

    def _nav_point(self, c: Copter, item: mi.MissionItem | None) -> npth.Vec | None:
        if item is None or item.command not in WAYPOINT_KINDS:
            return None
        return c.item_target_ned(item)

    def _following_nav(self, c: Copter, item: mi.MissionItem) -> mi.MissionItem | None:
        """The NAV item after `item` (not following jumps: AC_WPNav only looks one leg ahead)."""
        for it in c.mission_items[item.seq + 1:]:
            if mc.kind(it.command) == mc.NAV:
                return it
            if it.command == mc.DO_JUMP:
                return None
        return None

    def _start_spline(self, c: Copter, item: mi.MissionItem) -> None:
        self.stage = "spline"
        origin = tuple(c.pos_target_ned)
        dest = c.item_target_ned(item)
        self._nav_target = dest
        prev = self._prev_nav
        moving = prev is not None and prev.command in WAYPOINT_KINDS and prev.param1 == 0
        nxt = self._following_nav(c, item) if item.param1 == 0 else None
        nxt_pt = self._nav_point(c, nxt)
        prev_pt = self._nav_point(c, prev) if moving else None
        v0, v1 = npth.spline_tangents(prev_pt, origin, dest, nxt_pt,
                                      prev is not None and prev.command == mc.NAV_SPLINE_WAYPOINT,
                                      nxt is not None and nxt.command == mc.NAV_SPLINE_WAYPOINT,
                                      self._spline_tangent)
        leg = npth.SplineLeg(origin, dest, v0, v1)
        self._spline_tangent = leg.dest_tangent
        p = c.params
        speed = c.speed_override_mps or p["WPNAV_SPEED"] / 100.0
        end = speed if nxt is not None and nxt.command == mc.NAV_SPLINE_WAYPOINT and nxt_pt is not None else 0.0
        start_v = math.hypot(c.est.vel_ned_mps[0], c.est.vel_ned_mps[1]) if moving else 0.0
        self._tracker = npth.PathTracker(leg, npth.TrackLimits(speed, p["WPNAV_ACCEL"] / 100.0,
                                                               SPLINE_LAT_ACCEL, end), start_v)
        c._leg = None                                     # the spline replaces the straight-leg planner

    def _start_circle(self, c: Copter, item: mi.MissionItem) -> None:
        self.stage = "circle_approach"
        center = c.item_target_ned(item)
        self._nav_target = center
        r = abs(item.param3) if item.param3 != 0 else c.params["CIRCLE_RADIUS"] / 100.0
        p = c.params
        e = c.est.pos_ned_m
        self._circle = npth.LoiterCircle(center[:2], r, item.param1, item.param3 < 0, (e[0], e[1]),
                                         math.radians(abs(p["CIRCLE_RATE"])),
                                         c.speed_override_mps or p["WPNAV_SPEED"] / 100.0,
                                         p["WPNAV_ACCEL"] / 100.0)
        sn, se = self._circle.start_point()
        self._circle_d = center[2]
        c.start_leg((sn, se, center[2]))

    def run(self, c: Copter, dt_s: float) -> None:
        items = c.mission_items
        if self.done or self.index >= len(items):
            c.fly_leg(dt_s)
            return
        if self.paused:
            c.hold_on_ground_or_position(dt_s)
            return
        item = items[self.index]
        self._run_nav(c, item, dt_s)
        if self.cond is not None and not self.done and self.index < len(items):
            it, state = self.cond
            if self._condition_true(c, it, state):
                self.cond = None
                self._run_gap(c)
        self._yaw(c, dt_s)

    def _yaw(self, c: Copter, dt_s: float) -> None:
        if self.fixed_yaw is not None:
            before = c.yaw_t
            c.yaw_t = self.fixed_yaw.step(dt_s)
            c.yaw_rate_ff = (c.yaw_t - before) / dt_s if abs(c.yaw_t - before) < 1.0 else 0.0
        elif self.roi_ne is not None:
            p = c.est.pos_ned_m
            if math.hypot(self.roi_ne[0] - p[0], self.roi_ne[1] - p[1]) > 1.0:
                c.yaw_t = npth.bearing((p[0], p[1]), self.roi_ne)

    def _run_nav(self, c: Copter, item: mi.MissionItem, dt_s: float) -> None:
        st = self.stage
        if st == "takeoff":
            if not c.takeoff_run(dt_s):
                self._reached(c, item)
        elif st == "rtl":
            c.rtl.run(c, dt_s)
        elif st == "land_approach":
            if c.fly_leg(dt_s):
                self.stage = "land"
                c.land_start()
        elif st == "land":
            c.land_run(dt_s)
        elif st == "delay":
            c.hold_on_ground_or_position(dt_s)
            self.timer_s += dt_s
            if self.timer_s >= self._delay_s:
                self._reached(c, item)
        elif st == "leg":
            arrived = c.fly_leg(dt_s)
            radius = item.param2 if item.command == mc.NAV_WAYPOINT and item.param2 > 0 \
                else c.params["WPNAV_RADIUS"] / 100.0
            if arrived and c.distance_to_leg_end() <= radius:
                if item.command == mc.NAV_LOITER_UNLIM:
                    return
                self.stage = "hold"
                self.timer_s = 0.0
        elif st == "spline":
            pos, vel = self._tracker.step(dt_s)
            c.pos_target_ned = list(pos)
            c.fly_to_target(dt_s, vel_ff=(vel[0], vel[1]))
            c.climb_to(pos[2], dt_s, vel_ff_d=vel[2])
            if c.params["WP_YAW_BEHAVIOR"] == 1 and math.hypot(vel[0], vel[1]) > 1.0:
                c.yaw_t = math.atan2(vel[1], vel[0])
            radius = c.params["WPNAV_RADIUS"] / 100.0
            if self._tracker.done and (self._tracker.lim.end_speed_mps > 0
                                       or c.distance_from_target() <= radius):
                if item.param1 > 0:
                    self.stage = "hold"
                    self.timer_s = 0.0
                    c.start_leg(tuple(pos))
                else:
                    self._reached(c, item)
        elif st == "circle_approach":
            if c.fly_leg(dt_s) and c.distance_to_leg_end() <= 1.0:
                self.stage = "circle"
                c._leg = None
        elif st == "circle":
            pos, vel, yaw = self._circle.step(dt_s)
            c.pos_target_ned = [pos[0], pos[1], self._circle_d]
            c.fly_to_target(dt_s, vel_ff=vel)
            c.climb_to(self._circle_d, dt_s)
            if self.roi_ne is None and self.fixed_yaw is None:
                c.yaw_t = yaw                                   # nose to the centre, as AC_Circle
                c.yaw_rate_ff = self._circle.dir * self._circle.omega
            if self._circle.done:
                c.yaw_rate_ff = 0.0
                c.start_leg((pos[0], pos[1], self._circle_d))
                self._reached(c, item)
        elif st == "hold":
            c.fly_leg(dt_s)
            self.timer_s += dt_s
            if self.timer_s >= item.param1:
                self._reached(c, item)
