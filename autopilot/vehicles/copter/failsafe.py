"""The quadcopter's failsafes (ArduCopter's events.cpp / ekf_check.cpp / crash_check.cpp),
checked at the navigation rate in flight: the crash check (FS_CRASH_CHECK, crash.py), the GCS
and battery failsafes of autopilot/failsafe.py (the stack's `failsafes`: FS_GCS_ENABLE,
BATT_FS_LOW_ACT), then lost position in a mode that needs it -> LAND and stale RC in a pilot
mode -> LAND."""

from __future__ import annotations

from autopilot.estimation import NAV_DIVIDER
from autopilot.stack import CRITICAL
from autopilot.vehicles.copter import modes as md
from autopilot.vehicles.copter.crash import CrashCheck


class CopterFailsafes:
    def __init__(self, copter) -> None:
        self.c = copter
        self.crash = CrashCheck(copter)

    def check(self) -> None:
        c = self.c
        if self.crash.update(c.dt * NAV_DIVIDER):  # disarmed: nothing else to check
            return
        if c.failsafes.run(c) or not c.armed or c.landed:  # GCS, battery: autopilot/failsafe.py
            return
        if c.mode.needs_position and not c.est.position_ok:
            c.say(CRITICAL, "EKF failsafe: lost position, LAND")
            self.land()
        elif c.mode.pilot_mode and not c.rc_fresh():
            c.say(CRITICAL, "Radio Failsafe: LAND")
            self.land()

    def land(self) -> None:
        """LAND without the mode-change checks (the fallback when a failsafe's mode is refused)."""
        c = self.c
        c.mode = md.Land()
        c.mode.enter(c)

    @property
    def active(self) -> bool:
        """A failsafe condition holds now (SYS_STATUS / HEARTBEAT report it)."""
        c = self.c
        return (
            c.armed
            and not c.landed
            and (not c.est.position_ok or (c.mode.pilot_mode and not c.rc_fresh()) or c.failsafes.active)
        )
