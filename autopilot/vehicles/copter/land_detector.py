"""The quadcopter's land detector (ArduCopter's land_detector.cpp): low throttle while
descending with a small vertical speed for LAND_DETECT_S means landed; then the mission's
touchdown, the disarm after a landing, and the auto-disarm after DISARM_DELAY on the ground."""

from __future__ import annotations

from autopilot.stack import INFO

LAND_DETECT_S = 1.0


class LandDetector:
    def __init__(self, copter) -> None:
        self.c = copter
        self.land_timer_s = 0.0
        self.landed_timer_s = 0.0

    def update(self, dt_s: float, saturated_low: bool = False) -> None:
        """Run in flight after the controllers, at the control rate."""
        c = self.c
        e = c.est
        low = (
            saturated_low
            or (c.law == "pid" and c.mixer.limits.throttle_lower)
            or c.throttle_out < c.params["MOT_SPIN_MIN"] + 0.02
        )
        descending = c.landing or c.z_mode == "throttle" or c.vd_target > 0.0
        # ArduCopter also wants the vehicle still (its filtered earth-frame acceleration under
        # 1 m/s/s): a copter braking from cruise, its throttle low while a yaw saturates the
        # mixer, is not landing; here the horizontal speed under 1 m/s stands for "still", when
        # it is known (without a position fix the estimate's horizontal speed drifts)
        still = not e.position_ok or (abs(e.vel_ned_mps[0]) < 1.0 and abs(e.vel_ned_mps[1]) < 1.0)
        if low and descending and still and abs(e.vel_ned_mps[2]) < 1.0:
            self.land_timer_s += dt_s
        else:
            self.land_timer_s = 0.0
        if self.land_timer_s >= LAND_DETECT_S:
            self.land_timer_s = 0.0
            c.landed = True
            self.landed_timer_s = 0.0
            c.say(INFO, "Landed")
            if c.in_auto():
                c.auto.commands.on_landed()
            if c.landing:
                c.landing = False
                c.disarm(reason="landed")

    def auto_disarm(self, dt_s: float) -> None:
        """On the ground and armed: disarm after DISARM_DELAY s (0: never)."""
        c = self.c
        delay = c.params["DISARM_DELAY"]
        self.landed_timer_s += dt_s
        if delay > 0 and self.landed_timer_s >= delay:
            c.disarm(reason="auto disarm")
