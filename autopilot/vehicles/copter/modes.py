"""Flight modes with ArduCopter numbers. A mode turns pilot input, GUIDED targets or the
mission into position/attitude targets on the Copter; the Copter runs the controllers."""

from __future__ import annotations

from autopilot.stack import CTRL_ALL, CTRL_ATTITUDE, CTRL_RATE, CTRL_YAW, CTRL_Z, Mode, ModeRefused  # noqa: F401

STABILIZE, ALT_HOLD, AUTO, GUIDED, LOITER, RTL, LAND = 0, 2, 3, 4, 5, 6, 9


class Stabilize(Mode):
    number, name, pilot_mode = STABILIZE, "STABILIZE", True

    def run(self, c, dt_s: float) -> None:
        roll, pitch, yaw_rate = c.pilot.lean_and_yaw_rate()
        c.hold_yaw_with_rate(yaw_rate, dt_s)
        c.set_attitude_target(roll, pitch)
        c.throttle_direct(c.pilot.throttle_curve())


class AltHold(Mode):
    number, name, pilot_mode = ALT_HOLD, "ALT_HOLD", True
    control_bits = CTRL_RATE | CTRL_ATTITUDE | CTRL_YAW | CTRL_Z  # ArduCopter: altitude, no XY

    def enter(self, c) -> None:
        c.hold_current_altitude()

    def run(self, c, dt_s: float) -> None:
        roll, pitch, yaw_rate = c.pilot.lean_and_yaw_rate()
        c.hold_yaw_with_rate(yaw_rate, dt_s)
        c.set_attitude_target(roll, pitch)
        c.climb_at(c.pilot.climb_rate(), dt_s)


class Loiter(Mode):
    number, name, pilot_mode, needs_position, guided_flag = LOITER, "LOITER", True, True, True

    def enter(self, c) -> None:
        c.hold_current_position()

    def run(self, c, dt_s: float) -> None:
        vn, ve, yaw_rate = c.pilot.velocity_and_yaw_rate()
        c.hold_yaw_with_rate(yaw_rate, dt_s)
        c.move_position_target(vn, ve, dt_s)
        c.fly_to_target(dt_s)
        c.climb_at(c.pilot.climb_rate(), dt_s)


class Guided(Mode):
    number, name, needs_position, guided_flag = GUIDED, "GUIDED", True, True

    def enter(self, c) -> None:
        c.guided_velocity = None
        c.hold_current_position()

    def run(self, c, dt_s: float) -> None:
        if c.takeoff_run(dt_s):
            return
        gv = c.guided_velocity
        if gv is not None and c.now_us - c.guided_velocity_us > 3_000_000:
            c.guided_velocity = None  # velocity commands time out after 3 s, as ArduCopter
            c.hold_current_position()
            gv = None
        if gv is not None:
            c.move_position_target(gv[0], gv[1], dt_s, tracking=True)
            c.fly_to_target(dt_s, vel_ff=(gv[0], gv[1]))
            c.climb_at(-gv[2], dt_s)
        elif c.wpnav.active:
            c.wpnav.fly(dt_s)
        else:
            ff = c.guided_pos_ff
            if c.now_us - c.guided_pos_ff_us > 1_000_000:
                ff = (0.0, 0.0, 0.0)  # a stale trajectory point: hold it, no feed-forward
            c.fly_to_target(dt_s, vel_ff=(ff[0], ff[1]), speed_max=c.params["WPNAV_SPEED"] / 100.0)
            c.climb_to(c.pos_target_ned[2], dt_s, vel_ff_d=ff[2])


class Auto(Mode):
    number, name, needs_position, guided_flag = AUTO, "AUTO", True, True

    def enter(self, c) -> None:
        if not c.mission_items[1:]:
            raise ModeRefused("Mode change to AUTO failed: no mission")
        c.hold_current_position()
        c.auto.started = False
        if c.armed and not c.landed:
            c.auto.start()

    def run(self, c, dt_s: float) -> None:
        if not c.auto.started:
            c.hold_on_ground_or_position(dt_s)
            return
        c.auto.update(dt_s)


class Rtl(Mode):
    number, name, needs_position, guided_flag, armable = RTL, "RTL", True, True, False

    def enter(self, c) -> None:
        if c.landed:
            raise ModeRefused("Mode change to RTL failed: landed")
        c.rtl.start(c)

    def run(self, c, dt_s: float) -> None:
        c.rtl.run(c, dt_s)


class Land(Mode):
    number, name, armable = LAND, "LAND", False
    control_bits = CTRL_ALL  # ArduCopter lists LAND with the position modes

    def enter(self, c) -> None:
        c.land_start()

    def run(self, c, dt_s: float) -> None:
        c.land_run(dt_s)


MODES: dict[int, type[Mode]] = {m.number: m for m in (Stabilize, AltHold, Auto, Guided, Loiter, Rtl, Land)}


class RtlController:
    """Climb to RTL_ALT, fly home (or to the nearest rally point), loiter RTL_LOIT_TIME, then
    land there (or hold RTL_ALT_FINAL)."""

    def __init__(self) -> None:
        self.stage = "climb"
        self.timer_s = 0.0

    def start(self, c) -> None:
        p = c.params
        self.stage = "climb"
        self.timer_s = 0.0
        alt = max(p["RTL_ALT"] / 100.0, c.alt_above_home_m())
        home = c.home_ned()
        self.target_ned = home
        g = c.geofencing
        if g is not None:  # the nearest rally point or home (AP_Rally)
            t = g.return_target()
            self.target_ned = (t.ne_m[0], t.ne_m[1], home[2])
            if t.rally_index is not None:
                alt = max(alt, t.alt_m)
                c.say(6, f"RTL to rally point {t.rally_index + 1}")
        self.return_alt_m = alt
        c.hold_current_position()
        c.pos_target_ned[2] = home[2] - alt

    def run(self, c, dt_s: float) -> None:
        p = c.params
        home = self.target_ned
        if self.stage == "climb":
            c.fly_to_target(dt_s)
            c.climb_to(c.pos_target_ned[2], dt_s)
            if abs(c.est.pos_ned_m[2] - c.pos_target_ned[2]) < 0.5:
                self.stage = "return"
                c.wpnav.start((home[0], home[1], home[2] - self.return_alt_m))
        elif self.stage == "return":
            if c.wpnav.fly(dt_s):
                self.stage = "loiter"
        elif self.stage == "loiter":
            c.wpnav.fly(dt_s)
            self.timer_s += dt_s
            if self.timer_s * 1000.0 >= p["RTL_LOIT_TIME"]:
                final = p["RTL_ALT_FINAL"] / 100.0
                if final > 0:
                    self.stage = "final"
                    c.wpnav.start((home[0], home[1], home[2] - final))
                else:
                    self.stage = "land"
                    c.land_start()
        elif self.stage == "final":
            c.wpnav.fly(dt_s)
        else:
            c.land_run(dt_s)
