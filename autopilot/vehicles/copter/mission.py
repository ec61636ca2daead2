"""The quadcopter's mission callbacks (ArduCopter's mode_auto verify/start split): how each NAV
and CONDITION command is started and verified and what the DO commands do; the shared
MissionEngine (autopilot.mission) runs the list, DO_JUMP, the CONDITION gating and the reporting.

What each command does is listed in `autopilot.mission_commands.COPTER` (and the README);
geometry comes from `autopilot.nav_paths`, outputs from the stack's servo/relay and fence parts.
"""

from __future__ import annotations

import math

from autopilot import mission as mi
from autopilot import mission_commands as mc
from autopilot import nav_paths as npth
from autopilot.frames import geodetic_to_ne
from autopilot.mission import REACHED, RUNNING

INFO = 6
SPLINE_LAT_ACCEL = 2.5  # m/s^2 allowed on spline curves
DEFAULT_YAW_RATE_DPS = 30.0
WAYPOINT_KINDS = (mc.NAV_WAYPOINT, mc.NAV_SPLINE_WAYPOINT)


class CopterMission(mi.MissionCommands):
    """TAKEOFF climbs; WAYPOINT / LOITER_TIME fly a leg, then hold param1 s (a WAYPOINT's
    param2 > 0 is its acceptance radius, else WPNAV_RADIUS), except that a hold-0 WAYPOINT
    followed by a straight-leg item is flown through (`_pass_through_to`); LOITER_UNLIM holds at its point;
    SPLINE_WAYPOINT flies a Hermite curve; LOITER_TURNS circles; DELAY holds; LAND (at its
    position, if it has one) and RTL end the mission at the touchdown. ROI and CONDITION_YAW
    steer the nose on top of whichever NAV item flies."""

    def __init__(self, stack) -> None:
        super().__init__(stack)
        self.stage = ""
        self.timer_s = 0.0
        self.paused = False
        self.roi_ne: tuple[float, float] | None = None
        self.fixed_yaw: npth.YawSlew | None = None
        self.guided_limits: tuple[float, float, float, float] | None = None
        self.nav_target: npth.Vec | None = None
        self._tracker: npth.PathTracker | None = None
        self._circle: npth.LoiterCircle | None = None
        self._circle_d = 0.0
        self._spline_tangent: npth.Vec | None = None
        self._delay_s = 0.0
        self._cond_start_us = 0

    # -- the engine's entry points, with the yaw and pause on top ------------------------------
    def start(self, item: mi.MissionItem) -> None:
        if mi.is_nav(item.command):
            self.timer_s = 0.0
            self.nav_target = None
            if self.engine is not None and self.engine.prev_nav is None:
                self._spline_tangent = None
        super().start(item)

    def verify(self, item: mi.MissionItem, dt_s: float) -> int:
        if mi.is_condition(item.command):
            return super().verify(item, dt_s)
        if self.paused:
            self.stack.hold_on_ground_or_position(dt_s)
            return RUNNING
        result = super().verify(item, dt_s)
        self._steer_yaw(dt_s)
        if result != RUNNING and self.fixed_yaw is not None:
            self.fixed_yaw = None  # the next NAV item flies with its default yaw
            self.stack.yaw_rate_ff = 0.0
        return result

    def _steer_yaw(self, dt_s: float) -> None:
        c = self.stack
        if self.fixed_yaw is not None:
            before = c.yaw_t
            c.yaw_t = self.fixed_yaw.step(dt_s)
            c.yaw_rate_ff = (c.yaw_t - before) / dt_s if abs(c.yaw_t - before) < 1.0 else 0.0
        elif self.roi_ne is not None:
            p = c.est.pos_ned_m
            if math.hypot(self.roi_ne[0] - p[0], self.roi_ne[1] - p[1]) > 1.0:
                c.yaw_t = npth.bearing((p[0], p[1]), self.roi_ne)

    # -- NAV: start --------------------------------------------------------------------------
    def start_takeoff(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.stage = "takeoff"
        c.takeoff_start(max(item.alt_m, 1.0) if item.frame in mi.RELATIVE_FRAMES else max(item.alt_m - c.home[2], 1.0))

    def start_return_to_launch(self, item: mi.MissionItem) -> None:
        self.stage = "rtl"
        self.stack.rtl.start(self.stack)

    def start_land(self, item: mi.MissionItem) -> None:
        c = self.stack
        if item.has_position:
            self.stage = "land_approach"
            c.wpnav.start(c.item_target_ned(item, keep_alt=True))
        else:
            self.stage = "land"
            c.land_start()

    def start_waypoint(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.stage = "leg"
        self.nav_target = c.item_target_ned(item)
        c.wpnav.start(self.nav_target)
        nxt = self._pass_through_to(item)
        if nxt is not None:
            c.wpnav.set_next(c.item_target_ned(nxt))

    start_loiter_time = start_loiter_unlim = start_waypoint

    def _pass_through_to(self, item: mi.MissionItem) -> mi.MissionItem | None:
        """The NAV item a waypoint flies into without stopping, or None (stop there). As
        ArduCopter's mode_auto (set_next_wp): a NAV_WAYPOINT with no hold time, followed
        (DO items skipped, not through a DO_JUMP) by a WAYPOINT, LOITER_UNLIM or LOITER_TIME
        with a location; anything else (LAND, RTL, TAKEOFF, LOITER_TURNS, a spline) stops.
        WP_PASS_THRU 0 stops at every waypoint (the reference flights were recorded so)."""
        if item.command != mc.NAV_WAYPOINT or item.param1 > 0 or self.stack.params["WP_PASS_THRU"] != 1:
            return None
        nxt = self._following_nav(item)
        ok = (mc.NAV_WAYPOINT, mc.NAV_LOITER_UNLIM, mc.NAV_LOITER_TIME)
        return nxt if nxt is not None and nxt.command in ok and nxt.has_position else None

    def start_delay(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.stage = "delay"
        c.hold_current_position()
        if item.param1 >= 0:
            self._delay_s = item.param1
        else:  # a UTC time of day; sim time 0 is midnight UTC
            self._delay_s = npth.seconds_until_utc(
                c.now_us * 1e-6, int(item.param2), int(item.param3), int(item.param4)
            )

    def _following_nav(self, item: mi.MissionItem) -> mi.MissionItem | None:
        """The NAV item after `item`, not through a DO_JUMP (AC_WPNav looks one leg ahead)."""
        for it in self.stack.mission_items[item.seq + 1 :]:
            if mi.is_nav(it.command):
                return it
            if it.command == mc.DO_JUMP:
                return None
        return None

    def start_spline_waypoint(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.stage = "spline"
        origin = tuple(c.pos_target_ned)
        dest = c.item_target_ned(item)
        self.nav_target = dest
        prev = self.engine.prev_nav if self.engine else None
        moving = prev is not None and prev.command in WAYPOINT_KINDS and prev.param1 == 0
        nxt = self._following_nav(item) if item.param1 == 0 else None
        nxt_pt = c.item_target_ned(nxt) if nxt is not None and nxt.command in WAYPOINT_KINDS else None
        prev_pt = c.item_target_ned(prev) if moving else None
        next_spline = nxt_pt is not None and nxt.command == mc.NAV_SPLINE_WAYPOINT
        v0, v1 = npth.spline_tangents(
            prev_pt,
            origin,
            dest,
            nxt_pt,
            moving and prev.command == mc.NAV_SPLINE_WAYPOINT,
            next_spline,
            self._spline_tangent,
        )
        leg = npth.SplineLeg(origin, dest, v0, v1)
        self._spline_tangent = leg.dest_tangent
        p = c.params
        speed = c.speed_override_mps or p["WPNAV_SPEED"] / 100.0
        start_v = math.hypot(c.est.vel_ned_mps[0], c.est.vel_ned_mps[1]) if moving else 0.0
        self._tracker = npth.PathTracker(
            leg,
            npth.TrackLimits(speed, p["WPNAV_ACCEL"] / 100.0, SPLINE_LAT_ACCEL, speed if next_spline else 0.0),
            start_v,
        )
        c.wpnav.clear()  # the spline replaces the straight-leg planner

    def start_loiter_turns(self, item: mi.MissionItem) -> None:
        c = self.stack
        self.stage = "circle_approach"
        center = c.item_target_ned(item)
        self.nav_target = center
        r = abs(item.param3) if item.param3 != 0 else c.params["CIRCLE_RADIUS"] / 100.0
        p = c.params
        e = c.est.pos_ned_m
        self._circle = npth.LoiterCircle(
            center[:2],
            r,
            item.param1,
            item.param3 < 0,
            (e[0], e[1]),
            math.radians(abs(p["CIRCLE_RATE"])),
            c.speed_override_mps or p["WPNAV_SPEED"] / 100.0,
            p["WPNAV_ACCEL"] / 100.0,
        )
        sn, se = self._circle.start_point()
        self._circle_d = center[2]
        c.wpnav.start((sn, se, center[2]))

    # -- NAV: verify -------------------------------------------------------------------------
    def verify_takeoff(self, item: mi.MissionItem, dt_s: float) -> int:
        return RUNNING if self.stack.takeoff_run(dt_s) else REACHED

    def verify_return_to_launch(self, item: mi.MissionItem, dt_s: float) -> int:
        self.stack.rtl.run(self.stack, dt_s)
        return RUNNING  # ends at the touchdown (on_landed)

    def verify_land(self, item: mi.MissionItem, dt_s: float) -> int:
        c = self.stack
        if self.stage == "land_approach":
            if c.wpnav.fly(dt_s):
                self.stage = "land"
                c.land_start()
        else:
            c.land_run(dt_s)
        return RUNNING  # ends at the touchdown (on_landed)

    def verify_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        c = self.stack
        if self.stage == "leg":
            passing = c.wpnav.passing
            arrived = c.wpnav.fly(dt_s)
            if arrived and passing:
                return REACHED  # a fast waypoint: done once the target is there (AC_WPNav)
            radius = (
                item.param2 if item.command == mi.NAV_WAYPOINT and item.param2 > 0 else c.params["WPNAV_RADIUS"] / 100.0
            )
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

    def verify_delay(self, item: mi.MissionItem, dt_s: float) -> int:
        self.stack.hold_on_ground_or_position(dt_s)
        self.timer_s += dt_s
        return REACHED if self.timer_s >= self._delay_s else RUNNING

    def verify_spline_waypoint(self, item: mi.MissionItem, dt_s: float) -> int:
        c = self.stack
        if self.stage == "hold":
            return self.verify_waypoint(item, dt_s)
        pos, vel = self._tracker.step(dt_s)
        c.pos_target_ned = list(pos)
        c.fly_to_target(dt_s, vel_ff=(vel[0], vel[1]))
        c.climb_to(pos[2], dt_s, vel_ff_d=vel[2])
        if c.params["WP_YAW_BEHAVIOR"] == 1 and math.hypot(vel[0], vel[1]) > 1.0:
            c.yaw_t = math.atan2(vel[1], vel[0])
        if not self._tracker.done:
            return RUNNING
        if self._tracker.lim.end_speed_mps > 0:
            return REACHED  # passing through towards the next spline point
        if c.distance_from_target() > c.params["WPNAV_RADIUS"] / 100.0:
            return RUNNING
        self.stage = "hold"
        self.timer_s = 0.0
        c.wpnav.start(tuple(pos))
        return RUNNING

    def verify_loiter_turns(self, item: mi.MissionItem, dt_s: float) -> int:
        c = self.stack
        if self.stage == "circle_approach":
            if c.wpnav.fly(dt_s) and c.wpnav.distance_to_end() <= 1.0:
                self.stage = "circle"
                c.wpnav.clear()
            return RUNNING
        pos, vel, yaw = self._circle.step(dt_s)
        c.pos_target_ned = [pos[0], pos[1], self._circle_d]
        c.fly_to_target(dt_s, vel_ff=vel)
        c.climb_to(self._circle_d, dt_s)
        if self.roi_ne is None and self.fixed_yaw is None:
            c.yaw_t = yaw  # nose to the centre, as AC_Circle
            c.yaw_rate_ff = self._circle.dir * self._circle.omega
        if not self._circle.done:
            return RUNNING
        c.yaw_rate_ff = 0.0
        c.wpnav.start((pos[0], pos[1], self._circle_d))
        return REACHED

    # -- CONDITION ---------------------------------------------------------------------------
    def start_condition_delay(self, item: mi.MissionItem) -> None:
        self._cond_start_us = self.stack.now_us

    start_condition_distance = start_condition_delay

    def verify_condition_delay(self, item: mi.MissionItem, dt_s: float) -> int:
        return REACHED if (self.stack.now_us - self._cond_start_us) * 1e-6 >= item.param1 else RUNNING

    def verify_condition_distance(self, item: mi.MissionItem, dt_s: float) -> int:
        t = self.nav_target
        if t is None:
            return RUNNING
        return REACHED if math.dist(t, self.stack.est.pos_ned_m) < item.param1 else RUNNING

    def start_condition_yaw(self, item: mi.MissionItem) -> None:
        self.fixed_yaw = npth.YawSlew(
            self.stack.est.euler_rad[2],
            item.param1,
            item.param2,
            int(item.param3),
            item.param4 == 1,
            DEFAULT_YAW_RATE_DPS,
        )
        self.roi_ne = None

    def verify_condition_yaw(self, item: mi.MissionItem, dt_s: float) -> int:
        y = self.fixed_yaw
        return REACHED if y is None or y.reached(self.stack.est.euler_rad[2]) else RUNNING

    # -- DO ----------------------------------------------------------------------------------
    def do_change_speed(self, item: mi.MissionItem) -> None:
        if item.param2 > 0 and int(item.param1) in (0, 1):
            self.stack.set_speed_override(item.param2)
        elif item.param2 > 0:
            self.stack.say(INFO, "Change speed: climb/descent speed types ignored")

    def do_set_home(self, item: mi.MissionItem) -> None:
        self.stack.set_home_from_item(item)

    def do_set_roi_location(self, item: mi.MissionItem) -> None:
        o = self.stack.est.origin
        if (
            item.has_position
            and o is not None
            and not (item.command == mc.DO_SET_ROI and int(item.param1) == mc.ROI_NONE)
        ):
            self.roi_ne = geodetic_to_ne(o[0], o[1], item.lat_deg, item.lon_deg)
            self.fixed_yaw = None
        else:
            self.roi_ne = None

    do_set_roi = do_set_roi_location

    def do_set_roi_none(self, item: mi.MissionItem) -> None:
        self.roi_ne = None

    def do_pause_continue(self, item: mi.MissionItem) -> None:
        if item.param1 == 0:
            self._say(self.pause(True))

    def do_guided_limits(self, item: mi.MissionItem) -> None:
        self.guided_limits = (item.param1, item.param2, item.param3, item.param4)
        self.stack.say(INFO, "Guided limits stored")

    # -- pause, landing sequence -------------------------------------------------------------
    def pause(self, pause: bool) -> tuple[int, str | None]:
        """MAV_CMD_DO_PAUSE_CONTINUE in AUTO: hold where it is, or go on with the NAV item."""
        if pause and not self.paused:
            self.paused = True
            self.stack.hold_current_position()
            return 0, "Paused mission"
        if not pause and self.paused:
            self.paused = False
            item = self.engine.current_item() if self.engine else None
            if item is not None:
                self.start(item)
            return 0, "Resuming mission"
        return 0, None

    def land_start_index(self) -> int | None:
        for it in self.stack.mission_items[1:]:
            if it.command == mc.DO_LAND_START:
                return it.seq
        return None

    # -- end ---------------------------------------------------------------------------------
    def on_landed(self) -> None:
        """The touchdown ends a LAND or RTL item."""
        item = self.engine.current_item()
        if item is not None and item.command in (mi.NAV_LAND, mi.NAV_RETURN_TO_LAUNCH):
            self.engine.finish_current()

    def complete(self, last: mi.MissionItem | None, announce: bool) -> None:
        self.roi_ne = None
        self.paused = False
        if announce:
            self.stack.say(6, "Mission complete")
        if last is None:
            self.stack.hold_current_position()

    def idle(self, dt_s: float) -> None:
        self.stack.wpnav.fly(dt_s)
