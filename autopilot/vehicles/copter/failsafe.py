"""The quadcopter's failsafes (ArduCopter's events.cpp / ekf_check.cpp), checked at the
navigation rate in flight: lost position in a mode that needs it -> LAND; stale RC in a pilot
mode -> LAND; lost GCS with FS_GCS_ENABLE -> RTL (1) or LAND (2), LAND if RTL is refused."""
from __future__ import annotations

from autopilot.stack import ACCEPTED, CRITICAL
from autopilot.vehicles.copter import modes as md


class Failsafes:
    def __init__(self, copter) -> None:
        self.c = copter

    def check(self) -> None:
        c = self.c
        if not c.armed or c.landed:
            return
        if c.mode.needs_position and not c.est.position_ok:
            c.say(CRITICAL, "EKF failsafe: lost position, LAND")
            self._land()
        elif c.mode.pilot_mode and not c.rc_fresh():
            c.say(CRITICAL, "Radio Failsafe: LAND")
            self._land()
        elif c.gcs_lost and c.params["FS_GCS_ENABLE"] and c.mode.number not in (md.LAND, md.RTL):
            action = md.RTL if c.params["FS_GCS_ENABLE"] == 1 else md.LAND
            c.say(CRITICAL, "GCS Failsafe")
            if c.set_mode(action)[0] != ACCEPTED:
                self._land()

    def _land(self) -> None:
        c = self.c
        c.mode = md.Land()
        c.mode.enter(c)

    @property
    def active(self) -> bool:
        """A failsafe condition holds now (SYS_STATUS / HEARTBEAT report it)."""
        c = self.c
        return c.armed and not c.landed and (not c.est.position_ok or
            (c.mode.pilot_mode and not c.rc_fresh()) or (c.gcs_lost and bool(c.params["FS_GCS_ENABLE"])))
