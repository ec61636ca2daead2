"""The MAVLink services over an in-memory link with pymavlink's codec: parameters, commands,
streams, missions and MAVFTP refusal, as a GCS sees them."""

from __future__ import annotations

import math
import os

import pytest
from support import Harness, m

from autopilot.vehicles.copter import modes as md

MISSIONS = os.path.join(os.path.dirname(__file__), "..", "..", "missions")


def upload(h: Harness, items: list, use_int: bool = True, timeout_s: float = 5.0):
    """Mission upload as a GCS does it; returns the final MISSION_ACK."""
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_count_message(1, 1, len(items), 0))
    end = h.v.time_s + timeout_s
    answered = set()
    while h.v.time_s < end:
        h.run(0.02)
        for req in h.gcs.of_type("MISSION_REQUEST") + h.gcs.of_type("MISSION_REQUEST_INT"):
            if req.seq in answered:
                continue
            answered.add(req.seq)
            it = items[req.seq]
            h.gcs.send(it if use_int else it)
        acks = h.gcs.of_type("MISSION_ACK")
        if acks:
            return acks[-1]
    raise AssertionError("no MISSION_ACK")


def item(seq, cmd, lat=0.0, lon=0.0, alt=0.0, p1=0.0, p2=0.0, frame=m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
    return m.MAVLink_mission_item_int_message(
        1, 1, seq, frame, cmd, 0, 1, p1, p2, 0, 0, int(round(lat * 1e7)), int(round(lon * 1e7)), alt, 0
    )


def box_items():
    from gcs_tools.waypoints import load_wpl

    out = []
    for w in load_wpl(os.path.join(MISSIONS, "quad_box_30m.waypoints")):
        frame = {0: m.MAV_FRAME_GLOBAL_INT, 3: m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}[w.frame]
        out.append(item(w.seq, w.command, w.lat, w.lon, w.alt, w.param1, w.param2, frame))
    return out


@pytest.fixture()
def h():
    return Harness(seed=21)


def test_heartbeat_presents_an_arducopter_quadrotor(h):
    h.run(2.1)
    hbs = h.gcs.of_type("HEARTBEAT")
    assert len(hbs) == 3  # 1 Hz of sim time, t = 0, 1, 2
    hb = hbs[-1]
    assert (hb.type, hb.autopilot, hb.custom_mode) == (m.MAV_TYPE_QUADROTOR, m.MAV_AUTOPILOT_ARDUPILOTMEGA, 0)
    assert hb.base_mode & m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert not hb.base_mode & m.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.system_status == m.MAV_STATE_STANDBY
    assert hb.get_srcSystem() == 1 and hb.get_srcComponent() == 1


def test_param_list_has_count_and_stable_indices(h):
    h.gcs.send(m.MAVLink_param_request_list_message(1, 1))
    h.run(1.0)
    vals = h.gcs.of_type("PARAM_VALUE")
    n = len(h.c.params)
    assert len(vals) == n and {v.param_count for v in vals} == {n}
    assert sorted(v.param_index for v in vals) == list(range(n))
    by_name = {v.param_id: v for v in vals}
    assert by_name["PSC_POSXY_P"].param_index == h.c.params.index("PSC_POSXY_P")
    assert by_name["SYSID_THISMAV"].param_type == m.MAV_PARAM_TYPE_INT32


def test_param_set_accepted_is_echoed_and_applied(h):
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"ATC_RAT_RLL_P", 1.25, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.1)
    echo = [v for v in h.gcs.of_type("PARAM_VALUE") if v.param_id == "ATC_RAT_RLL_P"]
    assert echo and abs(echo[-1].param_value - 1.25) < 1e-6
    assert h.c.att.rate_pids[0].gains.p == 1.25  # the controller got the new gain


@pytest.mark.parametrize("value", [99.0, -1.0, float("nan"), float("inf")])
def test_param_set_refused_reports_old_value_and_why(h, value):
    old = h.c.params["ATC_RAT_RLL_P"]
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"ATC_RAT_RLL_P", value, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.1)
    echo = [v for v in h.gcs.of_type("PARAM_VALUE") if v.param_id == "ATC_RAT_RLL_P"]
    assert echo and echo[-1].param_value == pytest.approx(old)
    assert h.c.params["ATC_RAT_RLL_P"] == old
    assert any(t.startswith("Param refused: ATC_RAT_RLL_P") for t in h.statustexts())


def test_unknown_param_set_is_answered_with_statustext(h):
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"NO_SUCH_PARAM", 1.0, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.1)
    assert "Unknown parameter NO_SUCH_PARAM" in h.statustexts()
    assert not h.gcs.of_type("PARAM_VALUE")


def test_param_read_by_index_and_by_name(h):
    idx = h.c.params.index("WPNAV_SPEED")
    h.gcs.send(m.MAVLink_param_request_read_message(1, 1, b"", idx))
    h.gcs.send(m.MAVLink_param_request_read_message(1, 1, b"RTL_ALT", -1))
    h.run(0.1)
    got = {v.param_id: v.param_value for v in h.gcs.of_type("PARAM_VALUE")}
    assert got == {"WPNAV_SPEED": 500.0, "RTL_ALT": 1500.0}


def test_sim_noise_parameter_changes_the_gyro_at_run_time(h):
    h.run(2.0)

    def gyro_spread(seconds):
        xs = []
        h.until(lambda: xs.append(h.c.last_imu.gyro_frd_rads[0]) and False, seconds)
        mean = sum(xs) / len(xs)
        return math.sqrt(sum((x - mean) ** 2 for x in xs) / len(xs))

    quiet = gyro_spread(1.0)
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"SIM_GYR_RND", 5.0, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.05)
    loud = gyro_spread(1.0)
    assert quiet == pytest.approx(math.radians(0.1), rel=0.3)
    assert loud == pytest.approx(math.radians(5.0), rel=0.15)


def test_mavftp_gets_an_immediate_well_formed_nak(h):
    payload = bytes([7, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0]) + b"@PARAM/param.pck"
    h.gcs.send(m.MAVLink_file_transfer_protocol_message(0, 1, 1, list(payload + bytes(251 - len(payload)))))
    h.run(0.05)
    naks = h.gcs.of_type("FILE_TRANSFER_PROTOCOL")
    assert len(naks) == 1
    p = bytes(naks[0].payload)
    assert (p[0] | p[1] << 8, p[3], p[4], p[5], p[12]) == (
        8,
        129,
        1,
        4,
        10,
    )  # seq+1, NAK, size 1, OpenFileRO, FileNotFound
    assert (naks[0].target_system, naks[0].target_component) == (255, 190)


def test_request_message_autopilot_version_gets_ack_and_message(h):
    ack = h.command(m.MAV_CMD_REQUEST_MESSAGE, m.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    assert ack.result == m.MAV_RESULT_ACCEPTED
    av = h.gcs.of_type("AUTOPILOT_VERSION")
    assert av and av[-1].capabilities & m.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    assert av[-1].capabilities & m.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert not av[-1].capabilities & m.MAV_PROTOCOL_CAPABILITY_FTP  # honest: no MAVFTP


def test_set_message_interval_changes_the_stream_rate(h):
    h.run(1.0)
    ack = h.command(m.MAV_CMD_SET_MESSAGE_INTERVAL, m.MAVLINK_MSG_ID_ATTITUDE, 20000)  # 50 Hz
    assert ack.result == 0
    h.gcs.clear()
    h.run(2.0)
    n = len(h.gcs.of_type("ATTITUDE"))
    assert 95 <= n <= 101
    h.command(m.MAV_CMD_SET_MESSAGE_INTERVAL, m.MAVLINK_MSG_ID_ATTITUDE, -1)
    h.gcs.clear()
    h.run(1.0)
    assert h.gcs.of_type("ATTITUDE") == []


def test_request_data_stream_sets_a_group_rate(h):
    h.wait_position()
    h.gcs.send(m.MAVLink_request_data_stream_message(1, 1, m.MAV_DATA_STREAM_POSITION, 10, 1))
    h.run(0.1)
    h.gcs.clear()
    h.run(2.0)
    assert 19 <= len(h.gcs.of_type("GLOBAL_POSITION_INT")) <= 21


def test_streams_carry_the_telemetry_a_gcs_needs(h):
    h.run(5.0)
    for name in (
        "SYS_STATUS",
        "ATTITUDE",
        "GLOBAL_POSITION_INT",
        "LOCAL_POSITION_NED",
        "VFR_HUD",
        "GPS_RAW_INT",
        "RAW_IMU",
        "SCALED_PRESSURE",
        "SERVO_OUTPUT_RAW",
        "HOME_POSITION",
        "EXTENDED_SYS_STATE",
        "BATTERY_STATUS",
        "MISSION_CURRENT",
    ):
        assert h.gcs.of_type(name), f"no {name}"
    gps = h.gcs.of_type("GPS_RAW_INT")[-1]
    assert gps.fix_type == 3 and abs(gps.lat * 1e-7 - -35.363262) < 1e-4
    bat = h.gcs.of_type("BATTERY_STATUS")[-1]
    assert 12000 < bat.voltages[0] <= 12600


def test_position_modes_refused_before_a_position_estimate(h):
    h.run(0.5)
    ack = h.command(m.MAV_CMD_DO_SET_MODE, 1, md.GUIDED)
    assert ack.result == m.MAV_RESULT_FAILED
    assert "Mode change failed: GUIDED requires position" in h.statustexts()


def test_arming_refused_with_reason_after_gps_loss(h):
    h.wait_position()
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, md.GUIDED).result == 0
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"SIM_GPS_DISABLE", 1, m.MAV_PARAM_TYPE_INT32))
    h.run(2.0)
    ack = h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack.result == m.MAV_RESULT_FAILED
    assert "PreArm: Need 3D Fix" in h.statustexts()
    assert not h.c.armed


def test_gps_loss_in_flight_lands_the_vehicle(h):
    h.takeoff(8.0)
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"SIM_GPS_DISABLE", 1, m.MAV_PARAM_TYPE_INT32))
    h.run(2.0)
    assert h.c.mode.number == md.LAND
    assert "EKF failsafe: lost position, LAND" in h.statustexts()
    assert h.until(lambda: not h.c.armed, 60.0)
    assert h.v.x[2] == 0.0


def test_arm_in_land_mode_refused_and_force_arm_allowed(h):
    h.wait_position()
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, md.LAND).result == 0
    ack = h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack.result == m.MAV_RESULT_FAILED and "Arm: Mode LAND not armable" in h.statustexts()
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1, 21196).result == m.MAV_RESULT_ACCEPTED


def test_set_mode_message_is_acknowledged_like_do_set_mode(h):
    h.wait_position()
    h.gcs.clear()
    h.gcs.send(m.MAVLink_set_mode_message(1, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, md.GUIDED))
    h.run(1.1)
    ack = [a for a in h.gcs.of_type("COMMAND_ACK") if a.command == m.MAV_CMD_DO_SET_MODE]
    assert ack and ack[-1].result == 0
    assert h.gcs.of_type("HEARTBEAT")[-1].custom_mode == md.GUIDED


@pytest.mark.parametrize("mode", [7, 1, 99])
def test_unknown_modes_are_unsupported(h, mode):
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, mode).result == m.MAV_RESULT_UNSUPPORTED


def test_unknown_command_is_unsupported(h):
    assert h.command(m.MAV_CMD_DO_PARACHUTE, 1).result == m.MAV_RESULT_UNSUPPORTED


def test_takeoff_refused_when_disarmed_and_with_nan_altitude(h):
    h.wait_position()
    h.command(m.MAV_CMD_DO_SET_MODE, 1, md.GUIDED)
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10).result == m.MAV_RESULT_FAILED
    assert "Takeoff: vehicle not armed" in h.statustexts()
    h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, float("nan")).result == m.MAV_RESULT_DENIED


def test_mission_upload_and_download_round_trip(h):
    h.wait_position()
    items = box_items()
    ack = upload(h, items)
    assert ack.type == m.MAV_MISSION_ACCEPTED
    assert len(h.c.mission_items) == len(items)
    # download with MISSION_REQUEST_INT for some items and legacy MISSION_REQUEST for others
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_request_list_message(1, 1, 0))
    h.run(0.05)
    assert h.gcs.of_type("MISSION_COUNT")[-1].count == len(items)
    for seq in range(len(items)):
        cls = m.MAVLink_mission_request_int_message if seq % 2 else m.MAVLink_mission_request_message
        h.gcs.send(cls(1, 1, seq, 0))
    h.run(0.05)
    ints = {x.seq: x for x in h.gcs.of_type("MISSION_ITEM_INT")}
    floats = {x.seq: x for x in h.gcs.of_type("MISSION_ITEM")}
    assert set(ints) | set(floats) == set(range(len(items)))
    for seq in range(1, len(items)):
        sent = items[seq]
        if seq in ints:
            got = ints[seq]
            assert (got.command, got.x, got.y, got.z) == (sent.command, sent.x, sent.y, pytest.approx(sent.z))
        else:
            got = floats[seq]
            assert got.command == sent.command and got.x == pytest.approx(sent.x * 1e-7, abs=4e-6)  # float32 degrees
    home = floats[0]
    assert h.c.home is not None  # set at the first position fix
    assert home.x == pytest.approx(h.c.home[0], abs=4e-6)  # MISSION_ITEM carries float32 degrees


@pytest.mark.parametrize(
    "lat,lon,alt,result",
    [
        (91.0, 149.0, 10.0, m.MAV_MISSION_INVALID_PARAM5_X),
        (-35.0, 181.0, 10.0, m.MAV_MISSION_INVALID_PARAM6_Y),
        (-35.0, 149.0, 1e6, m.MAV_MISSION_INVALID_PARAM7),
    ],
)
def test_impossible_mission_item_is_refused_and_old_mission_kept(h, lat, lon, alt, result):
    h.wait_position()
    assert upload(h, box_items()).type == m.MAV_MISSION_ACCEPTED
    before = list(h.c.mission_items)
    bad = box_items()[:3] + [item(3, m.MAV_CMD_NAV_WAYPOINT, lat, lon, alt)]
    ack = upload(h, bad)
    assert ack.type == result
    assert h.c.mission_items == before
    assert any(t.startswith("Mission rejected: item 3") for t in h.statustexts())


def test_unsupported_mission_command_is_refused(h):
    h.wait_position()
    bad = box_items()[:2] + [item(2, m.MAV_CMD_DO_PARACHUTE)]
    assert upload(h, bad).type == m.MAV_MISSION_UNSUPPORTED


def test_mission_clear_and_count_zero(h):
    h.wait_position()
    upload(h, box_items())
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_clear_all_message(1, 1, 0))
    h.run(0.05)
    assert h.gcs.of_type("MISSION_ACK")[-1].type == m.MAV_MISSION_ACCEPTED
    assert len(h.c.mission_items) == 1  # home only
    assert h.command(m.MAV_CMD_DO_SET_MODE, 1, md.AUTO).result == m.MAV_RESULT_FAILED


def test_guided_target_with_nan_is_refused_by_statustext(h):
    h.takeoff(5.0)
    before = list(h.c.pos_target_ned)
    h.gcs.send(
        m.MAVLink_set_position_target_local_ned_message(
            0, 1, 1, m.MAV_FRAME_LOCAL_NED, 0b110111111000, float("nan"), 0, -5, 0, 0, 0, 0, 0, 0, 0, 0
        )
    )
    h.run(0.2)
    assert "Guided target: non-finite position" in h.statustexts()
    assert h.c.pos_target_ned == pytest.approx(before, abs=0.05)


def test_guided_global_target_is_flown_to(h):
    h.takeoff(5.0)
    from autopilot.frames import ned_to_geodetic

    o = h.c.est.origin
    lat, lon, _ = ned_to_geodetic(o[0], o[1], o[2], 15.0, -10.0, 0.0)
    h.send_global_target(lat, lon, 8.0)
    h.run(15.0)
    p = h.c.est.pos_ned_m
    assert math.hypot(p[0] - 15.0, p[1] + 10.0) < 0.5
    assert h.c.alt_above_home_m() == pytest.approx(8.0, abs=0.3)
