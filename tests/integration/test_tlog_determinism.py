"""The vehicle's own tlog (--tlog): simulated-time stamps, so the same seed, parameters and
commands give the same file byte for byte whatever the speedup, for every vehicle."""

from __future__ import annotations

import pytest
from support import m, record_scripted_flight

from autopilot.sitl.tlog_recorder import TLOG_EPOCH_US
from autopilot.sitl.vehicles import PLANTS, vehicle_class


def scripted_flight(path: str, speedup: float, ctrl: int = 0, plant: str = "quadcopter") -> None:
    """A GCS script as a scheduler task: commands at fixed simulated times (the guided mode,
    arm, take off to 5 m, a position target; a vehicle that refuses one answers the same way
    every time)."""
    v = vehicle_class(plant)(seed=9, extra_params={"CTRL_TYPE": ctrl})
    guided = v.stack.role("GUIDED")
    script = {
        4_000_000: m.MAVLink_command_long_message(1, 1, m.MAV_CMD_DO_SET_MODE, 0, 1, guided, 0, 0, 0, 0, 0),
        4_200_000: m.MAVLink_command_long_message(1, 1, m.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
        4_400_000: m.MAVLink_command_long_message(1, 1, m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 5),
        9_000_000: m.MAVLink_set_position_target_local_ned_message(
            0, 1, 1, m.MAV_FRAME_LOCAL_NED, 0b110111111000, 6.0, 2.0, -5.0, 0, 0, 0, 0, 0, 0, 0, 0
        ),
    }
    record_scripted_flight(v, path, script, 50, duration_s=14.0, speedup=speedup)


@pytest.mark.parametrize("ctrl", [0, 1], ids=["pid", "lqr"])
def test_same_flight_gives_the_same_tlog_at_any_speedup(tmp_path, ctrl):
    fast, paced = str(tmp_path / "fast.tlog"), str(tmp_path / "paced.tlog")
    scripted_flight(fast, 0, ctrl)  # as fast as possible
    scripted_flight(paced, 20.0, ctrl)  # paced at 20x wall clock (0.7 s)
    a, b = open(fast, "rb").read(), open(paced, "rb").read()
    assert len(a) > 20_000
    assert a == b
    first_stamp = int.from_bytes(a[:8], "big")
    assert TLOG_EPOCH_US <= first_stamp < TLOG_EPOCH_US + 1_000_000


@pytest.mark.parametrize("plant", sorted(set(PLANTS) - {"quadcopter"}))
def test_every_vehicle_gives_the_same_tlog_at_any_speedup(tmp_path, plant):
    fast, paced = str(tmp_path / "fast.tlog"), str(tmp_path / "paced.tlog")
    scripted_flight(fast, 0, 1, plant)
    scripted_flight(paced, 20.0, 1, plant)
    a, b = open(fast, "rb").read(), open(paced, "rb").read()
    assert len(a) > 20_000
    assert a == b


def test_tlog_has_the_commands_received_and_reads_with_pymavlink(tmp_path):
    from pymavlink import mavutil

    path = str(tmp_path / "f.tlog")
    scripted_flight(path, 0)
    log = mavutil.mavlink_connection(path)
    types, acks, alt = set(), [], 0.0
    while True:
        msg = log.recv_match()
        if msg is None:
            break
        types.add(msg.get_type())
        if msg.get_type() == "COMMAND_ACK":
            acks.append((msg.command, msg.result))
        if msg.get_type() == "GLOBAL_POSITION_INT":
            alt = max(alt, msg.relative_alt / 1000.0)
    assert {"COMMAND_LONG", "SET_POSITION_TARGET_LOCAL_NED", "HEARTBEAT", "ATTITUDE"} <= types
    assert (m.MAV_CMD_NAV_TAKEOFF, 0) in acks
    assert 4.5 < alt < 5.6
