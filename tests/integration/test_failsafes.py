"""GCS and battery failsafes in simulated time, per vehicle family (autopilot/failsafe.py):
the trigger lands FS_GCS_TIMEOUT simulated seconds after the last SYSID_MYGCS heartbeat,
whatever the wall clock does; a second GCS does not mask the loss; values a family cannot
honour are refused with the old value kept."""

from __future__ import annotations

import pytest
from support import FakeClock, MemoryGcs, m

from autopilot.mavlink.transport import MemoryTransport
from autopilot.sitl.runner import attach_mavlink
from autopilot.sitl.vehicles import vehicle_class
from autopilot.vehicles.copter import modes as md


class ScaledWall(FakeClock):
    """Wall clock = sim / speedup: what a paced vehicle sees at that speedup."""

    def __init__(self, vehicle, speedup: float) -> None:
        super().__init__(vehicle)
        self.k = speedup

    def wall_s(self) -> float:
        return self.vehicle.sched.time_us * 1e-6 / self.k


class Rig:
    def __init__(self, plant="quadcopter", speedup=1.0, **params) -> None:
        self.v = vehicle_class(plant)(seed=3, extra_params=params)
        self.c = self.v.stack
        self.t = MemoryTransport()
        self.server = attach_mavlink(self.v, [self.t], ScaledWall(self.v, speedup))
        self.gcs = MemoryGcs(self.t)  # sysid 255 = SYSID_MYGCS
        self.other = MemoryGcs(self.t, sysid=77)
        self.fs_text_t = None
        self.mode_t = {}

    def hb(self, gcs) -> None:
        gcs.send(m.MAVLink_heartbeat_message(m.MAV_TYPE_GCS, m.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3))

    def step(self, seconds: float, *senders, period_s: float = 1.0) -> None:
        """Run `seconds`, each sender heartbeating every `period_s` of sim time; note the sim
        time of the first GCS Failsafe text and of each mode first seen."""
        end = self.v.time_s + seconds
        next_hb = self.v.time_s
        while self.v.time_s < end - 1e-9:
            if senders and self.v.time_s >= next_hb - 1e-9:
                for g in senders:
                    self.hb(g)
                next_hb += period_s
            self.v.run_for(0.02)
            for s in self.gcs.pump():
                if s.get_type() == "STATUSTEXT" and s.text.startswith(("GCS Failsafe", "Battery")):
                    self.fs_text_t = self.fs_text_t or (self.v.time_s, s.text)
            self.mode_t.setdefault(self.c.mode.number, self.v.time_s)

    def copter_airborne(self) -> None:
        assert self.v.run_until(lambda: self.c.est.position_ok, 30)
        assert self.c.set_mode(md.GUIDED)[0] == 0 and self.c.arm()[0] == 0
        assert self.c.takeoff(10.0)[0] == 0
        self.step(12.0, self.gcs)
        assert self.c.alt_above_home_m() > 8.0


@pytest.mark.parametrize("speedup", [5.0, 20.0])
def test_copter_gcs_failsafe_fires_timeout_sim_seconds_after_the_last_heartbeat(speedup):
    r = Rig(speedup=speedup, FS_GCS_ENABLE=1, FS_GCS_TIMEOUT=5)
    r.copter_airborne()
    r.step(3.0, r.gcs)
    last = r.c.failsafes.gcs.last_heartbeat_us * 1e-6
    r.step(8.0)  # silence
    t, text = r.fs_text_t
    assert text == "GCS Failsafe: RTL"
    assert last + 5.0 < t <= last + 5.0 + 0.03  # first poll past the timeout
    assert r.mode_t[md.RTL] == pytest.approx(t, abs=0.021)
    assert r.c.failsafe_active
    r.step(1.0, r.gcs)
    assert not r.c.failsafe_active and r.c.mode.number == md.RTL  # cleared, mode kept


def test_failsafe_time_is_the_same_at_two_speedups():
    times = []
    for speedup in (5.0, 20.0):
        r = Rig(speedup=speedup, FS_GCS_ENABLE=5)
        r.copter_airborne()
        r.step(2.0, r.gcs)
        r.step(7.0)
        times.append((r.fs_text_t, r.mode_t.get(md.LAND)))
    assert times[0] == times[1] and times[0][0][1] == "GCS Failsafe: LAND"


def test_second_gcs_heartbeats_neither_feed_nor_mask_the_loss():
    r = Rig(FS_GCS_ENABLE=1)
    r.copter_airborne()
    r.step(9.0, r.other)  # sysid 77 alone keeps talking
    assert r.fs_text_t is not None and r.c.mode.number == md.RTL
    # and 77 alone never arms the monitor on a vehicle whose own GCS was never seen
    r2 = Rig(FS_GCS_ENABLE=1)
    r2.step(8.0, r2.other)
    assert r2.c.failsafes.gcs.last_heartbeat_us is None


def test_copter_enable_2_continues_the_mission_in_auto():
    from test_mavlink_services import box_items

    r = Rig(FS_GCS_ENABLE=2)
    assert r.v.run_until(lambda: r.c.home is not None, 30)
    r.c.set_mission([_item(x) for x in box_items()])
    assert r.c.set_mode(md.GUIDED)[0] == 0 and r.c.arm()[0] == 0 and r.c.takeoff(10.0)[0] == 0
    r.step(12.0, r.gcs)
    assert r.c.set_mode(md.AUTO)[0] == 0
    r.step(8.0)
    assert r.fs_text_t[1] == "GCS Failsafe: continuing the mission" and r.c.mode.number == md.AUTO


def _item(msg):
    from autopilot.mavlink.services.mission import MissionService

    return MissionService._to_item(msg)


def test_battery_failsafe_after_the_low_timer():
    r = Rig(BATT_LOW_VOLT=12.4, BATT_LOW_TIMER=2, BATT_FS_LOW_ACT=2)
    r.copter_airborne()  # hover current (10 A x 0.02 ohm sag) pulls it below 12.4 V
    assert r.c.battery.voltage_v < 12.4
    assert r.fs_text_t is not None and r.fs_text_t[1].startswith("Battery failsafe")
    assert r.c.mode.number == md.RTL


def test_blimp_refuses_gcs_failsafe_values_it_does_not_have():
    r = Rig("airship")
    r.gcs.send(m.MAVLink_param_set_message(1, 1, b"FS_GCS_ENABLE", 1.0, m.MAV_PARAM_TYPE_INT8))
    r.step(0.1)
    vals = [p for p in r.gcs.of_type("PARAM_VALUE") if p.param_id == "FS_GCS_ENABLE"]
    assert vals and vals[-1].param_value == 0.0 and r.c.params["FS_GCS_ENABLE"] == 0
    assert any(s.text == "Param refused: Blimp FS_GCS_ENABLE: 0 or 5 (LAND)" for s in r.gcs.of_type("STATUSTEXT"))
    r.gcs.send(m.MAVLink_param_set_message(1, 1, b"FS_GCS_ENABLE", 5.0, m.MAV_PARAM_TYPE_INT8))
    r.step(0.1)
    assert r.c.params["FS_GCS_ENABLE"] == 5


def test_plane_gcs_failsafe_is_fs_gcs_enabl_with_fs_long_actn():
    r = Rig("b747", FS_GCS_ENABL=1, FS_LONG_TIMEOUT=5)
    with pytest.raises(Exception, match="no glide mode"):
        r.c.params.set("FS_LONG_ACTN", 2)
    with pytest.raises(Exception, match="remrssi"):
        r.c.params.set("FS_GCS_ENABL", 2)
    assert "FS_GCS_ENABLE" not in r.c.params
    r.step(4.0, r.gcs)
    assert r.c.mode.number != 11  # ArduPlane RTL = 11
    r.step(7.0)
    assert r.fs_text_t[1] == "GCS Failsafe: RTL" and r.c.mode.number == 11
