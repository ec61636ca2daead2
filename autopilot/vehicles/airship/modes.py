"""Airship modes with ArduPilot Blimp numbers (pymavlink mode_mapping_blimp): 0 LAND, 1 MANUAL,
2 VELOCITY, 3 LOITER, 4 RTL, 5 AUTO, 6 HOLD (the mission callbacks are in mission.py).

LOITER holds the cruise speed and an altitude (the one at entry, then the GCS's position or
takeoff targets). AUTO flies the mission as altitude targets at along-track positions. LAND
sinks at LAND_SPEED at cruise speed (the elevator needs airspeed) and cuts the motors below
LAND_ALT_LOW. HOLD stops the motors (Blimp's HOLD: the neutrally buoyant hull floats on).
MANUAL maps the sticks to thrust and elevator. VELOCITY and RTL are refused: they need the
lateral and yaw axes this longitudinal model does not have."""

from __future__ import annotations

from autopilot.stack import INFO, Mode, ModeRefused

LAND, MANUAL, VELOCITY, LOITER, RTL, AUTO, HOLD = 0, 1, 2, 3, 4, 5, 6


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
        stack.climb_to(-1.0, p["LAND_SPEED"])  # below the ground: keep sinking until low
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


class _Refused(Mode):
    """A Blimp mode this model lists but cannot fly: entering it is refused with `why`."""

    why = ""

    def enter(self, stack) -> None:
        raise ModeRefused(self.why)

    def run(self, stack, dt_s: float) -> None:  # never entered
        stack.demand = "idle"


class Velocity(_Refused):
    number, name = VELOCITY, "VELOCITY"
    why = "VELOCITY: the airship has no lateral axes; use LOITER"


class Loiter(Mode):
    number, name = LOITER, "LOITER"
    needs_position = True
    guided_flag = False  # ArduPilot Blimp never sets GUIDED_ENABLED in base_mode

    def enter(self, stack) -> None:
        stack.hold_altitude_here()
        stack.speed_target = stack.cruise_speed()

    def run(self, stack, dt_s: float) -> None:
        stack.fly()


class Rtl(_Refused):
    number, name = RTL, "RTL"
    why = "RTL: the airship cannot turn back; use LAND"


class Auto(Mode):
    number, name = AUTO, "AUTO"
    needs_position = True

    def enter(self, stack) -> None:
        if not stack.mission_items[1:]:
            raise ModeRefused("AUTO: no mission")
        stack.hold_altitude_here()
        if stack.armed:
            stack.auto.start()

    def run(self, stack, dt_s: float) -> None:
        if not stack.auto.started:
            stack.auto.start()
        stack.auto.update(dt_s)
        if stack.mode is self and stack.armed:
            stack.fly()


class Hold(Mode):
    number, name = HOLD, "HOLD"

    def run(self, stack, dt_s: float) -> None:
        stack.demand = "idle"


MODES = {c.number: c for c in (Land, Manual, Velocity, Loiter, Rtl, Auto, Hold)}
