"""DORA's modes with ArduPilot Blimp numbers (pymavlink mode_mapping_blimp): 0 LAND, 1 MANUAL,
3 LOITER, 4 RTL, 5 AUTO. LOITER holds position, height and heading; DORA has no side thruster, so
in a wind the hover heading follows the nose into the wind (DWV_TAU). Blimp has no GUIDED: LOITER
takes its role and accepts SET_POSITION_TARGET_* / DO_REPOSITION as a new hold point. The AUTO
mission's callbacks are in mission.py."""

from __future__ import annotations

from autopilot.stack import Mode, ModeRefused

LAND, MANUAL, VELOCITY, LOITER, RTL, AUTO = 0, 1, 2, 3, 4, 5


class Manual(Mode):
    """Sticks straight to the thrusters: pitch = common thrust, yaw = differential, throttle = T3."""

    number, name, pilot_mode = MANUAL, "MANUAL", True

    def run(self, s, dt_s: float) -> None:
        s.manual_outputs()


class Loiter(Mode):
    number, name, needs_position = LOITER, "LOITER", True  # Blimp: no GUIDED_ENABLED in base_mode

    def enter(self, s) -> None:
        s.hold_here()

    def run(self, s, dt_s: float) -> None:
        s.fly_leg(dt_s)


class Auto(Mode):
    number, name, needs_position = AUTO, "AUTO", True

    def enter(self, s) -> None:
        if len(s.mission_items) < 2:
            raise ModeRefused("Mode change failed: AUTO needs a mission")
        s.hold_here()
        if s.armed:
            s.auto.start()

    def run(self, s, dt_s: float) -> None:
        if s.auto.started:
            s.auto.update(dt_s)
        else:
            s.fly_leg(dt_s)


class Rtl(Mode):
    number, name, needs_position = RTL, "RTL", True

    def enter(self, s) -> None:
        if s.home is None:
            raise ModeRefused("Mode change failed: RTL needs a home")
        s.rtl_start()

    def run(self, s, dt_s: float) -> None:
        s.rtl_run(dt_s)


class Land(Mode):
    number, name, needs_position = LAND, "LAND", False

    def enter(self, s) -> None:
        s.land_start()

    def run(self, s, dt_s: float) -> None:
        s.land_run(dt_s)


MODES = {c.number: c for c in (Land, Manual, Loiter, Rtl, Auto)}
