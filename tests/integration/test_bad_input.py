"""Malformed and hostile input while hovering: each gets a MAVLink-level answer (or is
dropped and counted) and the vehicle keeps flying."""

from __future__ import annotations

import random

import pytest
from support import Harness, m

from autopilot.vehicles.copter import modes as md


@pytest.fixture(scope="module")
def flying():
    h = Harness(seed=31)
    h.takeoff(10.0)
    h.run(2.0)
    return h


def still_hovering(h, alt=10.0, tol=0.7):
    return h.c.armed and h.c.mode.number == md.GUIDED and abs(-h.v.x[2] - alt) < tol


def test_garbage_bytes_are_counted_and_ignored(flying):
    h = flying
    rng = random.Random(4)
    bad0 = h.server.bad_packets
    for _ in range(200):
        h.gcs.send_raw(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300))))
    h.run(1.0)
    assert h.server.bad_packets > bad0
    assert h.server.handler_errors == 0
    assert still_hovering(h)


def test_truncated_and_corrupted_frames_do_not_swallow_the_next_request(flying):
    h = flying
    good = m.MAVLink(None, srcSystem=255, srcComponent=190)
    frame = m.MAVLink_param_request_read_message(1, 1, b"RTL_ALT", -1).pack(good)
    corrupt = bytearray(frame)
    corrupt[-1] ^= 0xFF  # bad CRC
    h.gcs.send_raw(frame[:7])  # truncated
    h.gcs.send_raw(bytes(corrupt))
    h.gcs.clear()
    h.gcs.send(m.MAVLink_param_request_read_message(1, 1, b"RTL_ALT", -1))
    h.run(0.1)
    vals = [v for v in h.gcs.of_type("PARAM_VALUE") if v.param_id == "RTL_ALT"]
    assert len(vals) == 1  # only the valid request was answered
    assert still_hovering(h)


def test_messages_for_another_system_are_ignored(flying):
    h = flying
    h.gcs.clear()
    h.gcs.send(m.MAVLink_command_long_message(7, 1, m.MAV_CMD_NAV_LAND, 0, 0, 0, 0, 0, 0, 0, 0))
    h.run(0.2)
    assert not h.gcs.of_type("COMMAND_ACK")
    assert still_hovering(h)


def test_unhandled_message_types_are_ignored(flying):
    h = flying
    ign0 = sum(link.stats.ignored for link in h.server.links)
    h.gcs.send(m.MAVLink_debug_message(0, 1, 2.0))
    h.gcs.send(m.MAVLink_gps_inject_data_message(1, 1, 3, [0] * 110))
    h.run(0.1)
    assert sum(link.stats.ignored for link in h.server.links) >= ign0 + 2
    assert still_hovering(h)


@pytest.mark.parametrize(
    "command,params",
    [
        (m.MAV_CMD_NAV_TAKEOFF, [0, 0, 0, 0, 0, 0, float("nan")]),
        (m.MAV_CMD_DO_CHANGE_SPEED, [1, float("inf"), -1, 0, 0, 0, 0]),
        (m.MAV_CMD_DO_SET_MODE, [1, float("nan"), 0, 0, 0, 0, 0]),
        (m.MAV_CMD_COMPONENT_ARM_DISARM, [float("nan"), 0, 0, 0, 0, 0, 0]),
        (m.MAV_CMD_DO_SET_HOME, [0, 0, 0, 0, 95.0, 400.0, 0]),
        (m.MAV_CMD_DO_REPOSITION, [-1, 0, 0, 0, float("nan"), 149.0, 10.0]),
        (m.MAV_CMD_DO_CHANGE_SPEED, [1, 1000.0, -1, 0, 0, 0, 0]),
    ],
)
def test_out_of_range_or_nan_commands_are_denied(flying, command, params):
    h = flying
    ack = h.command(command, *params)
    assert ack.result == m.MAV_RESULT_DENIED
    assert still_hovering(h)


def test_disarm_in_flight_is_refused_without_force(flying):
    h = flying
    ack = h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 0)
    assert ack.result == m.MAV_RESULT_FAILED
    assert "Disarm: vehicle is flying (use force)" in h.statustexts()
    assert still_hovering(h)


def test_pilot_mode_without_rc_is_refused_in_flight(flying):
    h = flying
    ack = h.command(m.MAV_CMD_DO_SET_MODE, 1, md.STABILIZE)
    assert ack.result == m.MAV_RESULT_FAILED
    assert still_hovering(h)


def test_param_flood_with_nan_keeps_flying(flying):
    h = flying
    for name in (b"ATC_RAT_RLL_P", b"PSC_ACCZ_P", b"MOT_THST_HOVER", b"ANGLE_MAX"):
        for bad in (float("nan"), float("inf"), -1e9, 1e9):
            h.gcs.send(m.MAVLink_param_set_message(1, 1, name, bad, m.MAV_PARAM_TYPE_REAL32))
    h.run(2.0)
    assert h.c.params["ATC_RAT_RLL_P"] == 1.5 and h.c.params["MOT_THST_HOVER"] == 0.44
    assert still_hovering(h)


def test_lost_gcs_link_keeps_the_vehicle_flying_by_default(flying):
    h = flying
    h.run(10.0)  # nothing received for 10 s (FS_GCS_ENABLE = 0, as ArduPilot)
    assert still_hovering(h)
