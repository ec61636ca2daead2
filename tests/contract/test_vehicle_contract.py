"""What every registered vehicle owes a GCS, whatever its physics: an ArduPilot HEARTBEAT with
mode numbers pymavlink names correctly, the standard streams, clear refusals of unknown modes,
bad parameters and bad mission items, and bit-for-bit determinism."""

from __future__ import annotations

import math

import pytest
from pymavlink import mavutil
from support import Harness, m

from autopilot.sitl.vehicles import PLANTS

pytestmark = pytest.mark.parametrize("plant", sorted(PLANTS))


def _hb(h: Harness):
    hbs = h.gcs.of_type("HEARTBEAT")
    assert hbs, "no HEARTBEAT"
    return hbs[-1]


def test_heartbeat_names_the_vehicle_and_its_mode_as_pymavlink_does(plant):
    h = Harness(plant=plant)
    h.run(2.5)
    hb = _hb(h)
    assert hb.type == h.v.MAV_TYPE
    assert hb.autopilot == m.MAV_AUTOPILOT_ARDUPILOTMEGA
    assert hb.base_mode & m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert mavutil.mode_string_v10(hb) == h.c.mode.name


def test_every_mode_number_is_the_ardupilot_one_for_this_vehicle_type(plant):
    h = Harness(plant=plant)
    table = mavutil.AP_MAV_TYPE_MODE_MAP_DEFAULT[h.v.MAV_TYPE]
    for number, cls in h.c.MODES.items():
        assert table.get(number) == cls.name, f"mode {number} is {cls.name} here, {table.get(number)} in ArduPilot"
    for role, number in h.c.ROLES.items():
        assert number in h.c.MODES, f"role {role} names mode {number}, which does not exist"


def test_an_unknown_mode_is_refused_with_a_reason(plant):
    h = Harness(plant=plant)
    h.run(1.0)
    before = h.c.mode.number
    ack = h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 99)
    assert ack.result == m.MAV_RESULT_UNSUPPORTED
    assert any("Mode 99 not supported" in t for t in h.statustexts())
    assert h.c.mode.number == before


def test_the_standard_streams_flow(plant):
    h = Harness(plant=plant)
    h.run(6.0)
    got = {x.get_type() for x in h.gcs.received}
    for name in ("HEARTBEAT", "SYS_STATUS", "ATTITUDE", "VFR_HUD", "GPS_RAW_INT", "SYSTEM_TIME"):
        assert name in got, f"{name} never sent"
    att = h.gcs.of_type("ATTITUDE")[-1]
    assert all(math.isfinite(v) for v in (att.roll, att.pitch, att.yaw))


def test_a_nan_parameter_is_refused_and_the_old_value_reported(plant):
    h = Harness(plant=plant)
    h.run(0.5)
    old = h.v.params["SYSID_MYGCS"]
    h.gcs.clear()
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"SYSID_MYGCS", float("nan"), m.MAV_PARAM_TYPE_REAL32))
    h.run(0.3)
    vals = [p for p in h.gcs.of_type("PARAM_VALUE") if p.param_id == "SYSID_MYGCS"]
    assert vals and vals[-1].param_value == old
    assert h.v.params["SYSID_MYGCS"] == old


def test_a_mission_item_with_nan_latitude_is_rejected(plant):
    h = Harness(plant=plant)
    h.run(0.5)
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_count_message(1, 1, 2, 0))
    h.run(0.2)
    assert h.gcs.of_type("MISSION_REQUEST") or h.gcs.of_type("MISSION_REQUEST_INT")
    home = m.MAVLink_mission_item_int_message(1, 1, 0, 0, 16, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0)
    bad = m.MAVLink_mission_item_int_message(1, 1, 1, 3, 16, 0, 1, 0, 0, 0, 0, 2**31 - 1, 0, float("nan"), 0)
    h.gcs.send(home)
    h.run(0.2)
    h.gcs.send(bad)
    h.run(0.2)
    acks = h.gcs.of_type("MISSION_ACK")
    assert acks and acks[-1].type != m.MAV_MISSION_ACCEPTED


def test_garbage_bytes_do_not_stop_the_vehicle(plant):
    h = Harness(plant=plant)
    h.run(1.0)
    h.gcs.send_raw(b"\xfd\x09\x00\x00\x00\xff\xbe" + bytes(range(40)))
    h.gcs.clear()
    h.run(2.0)
    assert len(h.gcs.of_type("HEARTBEAT")) >= 2


def test_same_seed_same_packets(plant):
    def run() -> list[bytes]:
        h = Harness(plant=plant, seed=4)
        h.run(4.0)
        return list(h.transport.sent)

    assert run() == run()
