"""Who may fly it, in simulated time: the signing policy (unsigned, wrongly signed and
replayed frames dropped, replies signed, SETUP_SIGNING refused while armed, the state kept
across a restart), SYSID_ENFORCE (only SYSID_MYGCS steers, everyone reads), the command
refusals the fuzzer asks for, and MAVSDK's and QGroundControl's mission items flown."""

from __future__ import annotations

import math

from support import FakeClock, Harness, MemoryGcs, m

from autopilot.mavlink.signing import SigningPolicy, key_from_passphrase, sim_timestamp
from autopilot.mavlink.transport import MemoryTransport
from autopilot.sitl.runner import attach_mavlink
from autopilot.sitl.vehicles import vehicle_class
from autopilot.vehicles.copter import modes as md

KEY = key_from_passphrase("correct horse battery staple")


def signed_gcs(h, sysid: int = 255, key: bytes = KEY, link_id: int = 7) -> MemoryGcs:
    """A GCS with the key on `h`'s transport (a Harness, or a MemoryTransport itself)."""
    g = MemoryGcs(getattr(h, "transport", h), sysid, 190)
    g.mav.signing.secret_key = key
    g.mav.signing.sign_outgoing = True
    g.mav.signing.link_id = link_id
    g.mav.signing.timestamp = sim_timestamp(0) + 10_000_000
    g.parser.signing.secret_key = key  # and check what comes back
    return g


def keyed(**kw) -> Harness:
    h = Harness(**kw)
    h.server.signing.set_key(KEY, save=False)
    return h


def param_set(name: str, value: float):
    return m.MAVLink_param_set_message(1, 1, name.encode(), value, m.MAV_PARAM_TYPE_REAL32)


def test_with_a_key_unsigned_and_wrongly_signed_frames_are_dropped_and_counted():
    h = keyed()
    h.run(0.5)
    h.gcs.send(param_set("WPNAV_SPEED", 700))  # unsigned
    signed_gcs(h, key=bytes(32 * [7])).send(param_set("WPNAV_SPEED", 710))  # another key
    h.run(1.0)
    assert h.c.params["WPNAV_SPEED"] != 700 and h.c.params["WPNAV_SPEED"] != 710
    assert h.server.signing.refused == 2
    assert h.server.bad_packets == 0  # not counted as corrupt
    h.run(1.5)
    assert any(x.name == "SIG_BAD" and x.value == 2 for x in h.gcs.of_type("NAMED_VALUE_INT"))
    assert any("Signing: 2 frames refused" in t for t in h.statustexts())


def test_a_signed_gcs_is_obeyed_and_every_reply_is_signed_with_the_key():
    h = keyed()
    g = signed_gcs(h)
    h.run(0.5)
    g.send(param_set("WPNAV_SPEED", 700))
    h.run(0.5)
    assert h.c.params["WPNAV_SPEED"] == 700
    frames = [b for b in h.transport.sent if b[0] == 0xFD]
    assert frames and all(b[2] & 1 for b in frames)  # MAVLINK_IFLAG_SIGNED
    assert any(x.get_type() == "PARAM_VALUE" for x in g.pump())  # g's parser checked the signatures
    assert g.parser.signing.badsig_count == 0


def test_a_replayed_frame_is_refused():
    h = keyed()
    g = signed_gcs(h)
    h.run(0.5)
    first = bytes(param_set("WPNAV_SPEED", 700).pack(g.mav))
    g.send_raw(first)
    h.run(0.2)
    g.send(param_set("WPNAV_SPEED", 800))
    h.run(0.2)
    g.send_raw(first)
    h.run(0.2)
    assert h.c.params["WPNAV_SPEED"] == 800
    assert h.server.signing.refused_replay == 1


def test_radio_status_may_come_unsigned_and_a_trusted_link_takes_anything():
    v = vehicle_class("quadcopter")(seed=1)
    plain, trusted = MemoryTransport("plain"), MemoryTransport("usb")
    server = attach_mavlink(v, [plain, trusted], FakeClock(v), signing=SigningPolicy(KEY), trusted=(1,))
    g1, g2 = MemoryGcs(plain), MemoryGcs(trusted)
    v.run_for(0.5)
    g1.send(m.MAVLink_radio_status_message(200, 180, 50, 30, 20, 0, 0))
    g1.send(param_set("WPNAV_SPEED", 600))
    g2.send(param_set("WPNAV_SPEED", 650))
    v.run_for(0.5)
    assert v.stack.params["WPNAV_SPEED"] == 650
    assert server.signing.refused == 1  # the PARAM_SET on the plain link


def test_setup_signing_sets_the_key_is_refused_while_armed_and_zero_clears_it():
    h = Harness()
    g = signed_gcs(h)
    h.gcs.send(m.MAVLink_setup_signing_message(1, 1, list(KEY), sim_timestamp(0)))
    h.run(0.5)
    assert h.server.signing.key == KEY
    h.wait_position()  # armed by the stack: h.gcs is unsigned now
    assert h.c.set_mode(md.GUIDED)[0] == 0 and h.c.arm()[0] == 0
    g.send(m.MAVLink_setup_signing_message(1, 1, [0] * 32, 0))
    h.run(0.5)
    assert h.server.signing.key == KEY
    assert any("refused while armed" in t for t in h.statustexts())
    h.c.disarm(True)
    g.send(m.MAVLink_setup_signing_message(1, 1, [0] * 32, 0))
    h.run(0.5)
    assert h.server.signing.key is None
    h.gcs.send(param_set("WPNAV_SPEED", 555))  # unsigned works again
    h.run(0.3)
    assert h.c.params["WPNAV_SPEED"] == 555


def test_the_signing_state_survives_a_restart_so_an_old_frame_cannot_be_replayed(tmp_path):
    store = str(tmp_path / "p.parm.signing")
    pol = SigningPolicy(KEY, store)
    v = vehicle_class("quadcopter")(seed=1)
    t = MemoryTransport()
    attach_mavlink(v, [t], FakeClock(v), signing=pol)
    g = signed_gcs(t)
    v.run_for(0.5)
    old = bytes(param_set("WPNAV_SPEED", 700).pack(g.mav))
    t.inject(old)
    v.run_for(0.5)
    assert v.stack.params["WPNAV_SPEED"] == 700
    pol.save()
    v2 = vehicle_class("quadcopter")(seed=1)
    t2 = MemoryTransport()
    pol2 = SigningPolicy(None, store)  # the key comes back from the store
    attach_mavlink(v2, [t2], FakeClock(v2), signing=pol2)
    assert pol2.key == KEY
    t2.inject(old)
    v2.run_for(0.5)
    assert v2.stack.params["WPNAV_SPEED"] != 700
    assert pol2.refused_replay == 1


def test_with_sysid_enforce_only_sysid_mygcs_steers_and_everyone_reads():
    h = Harness()
    h.c.params.set("SYSID_ENFORCE", 1, save=False)
    other = MemoryGcs(h.transport, 250, 190)
    h.wait_position()
    speed = h.c.params["WPNAV_SPEED"]
    other.send(m.MAVLink_command_long_message(1, 1, m.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0))
    other.send(param_set("WPNAV_SPEED", 700))
    other.send(m.MAVLink_mission_count_message(1, 1, 3, 0))
    other.send(m.MAVLink_param_request_read_message(1, 1, b"SYSID_MYGCS", -1))
    other.send(
        m.MAVLink_command_long_message(
            1, 1, m.MAV_CMD_SET_MESSAGE_INTERVAL, 0, m.MAVLINK_MSG_ID_ATTITUDE, 100000, 0, 0, 0, 0, 0
        )
    )
    h.run(0.5)
    got = h.gcs.received
    acks = {a.command: a.result for a in got if a.get_type() == "COMMAND_ACK" and a.target_system == 250}
    assert acks[m.MAV_CMD_COMPONENT_ARM_DISARM] == m.MAV_RESULT_DENIED
    assert acks[m.MAV_CMD_SET_MESSAGE_INTERVAL] == m.MAV_RESULT_ACCEPTED  # a read
    assert not h.c.armed and h.c.params["WPNAV_SPEED"] == speed
    assert any(x.get_type() == "MISSION_ACK" and x.type == m.MAV_MISSION_DENIED for x in got)
    assert any(x.get_type() == "PARAM_VALUE" and x.param_id == "SYSID_MYGCS" and x.param_value == 255 for x in got)
    assert any("from 250 refused: SYSID_MYGCS 255" in t for t in h.statustexts())
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == m.MAV_RESULT_ACCEPTED  # sysid 255


def test_absurd_command_values_are_refused_with_one_ack_each():
    h = Harness()
    h.takeoff(5.0)
    for cmd, params in [
        (m.MAV_CMD_GET_MESSAGE_INTERVAL, (math.nan,)),
        (m.MAV_CMD_GET_MESSAGE_INTERVAL, (math.inf,)),
        (m.MAV_CMD_GET_MESSAGE_INTERVAL, (-math.inf,)),
        (m.MAV_CMD_DO_CHANGE_SPEED, (1, -1e9)),
        (m.MAV_CMD_CONDITION_YAW, (1e6, 10, 1, 0)),
        (m.MAV_CMD_CONDITION_YAW, (-5, 10, 1, 0)),
        (m.MAV_CMD_DO_REPOSITION, (-1, 0, 0, 0, 0, 0, 10)),
    ]:
        ack = h.command(cmd, *params)
        assert ack.result == m.MAV_RESULT_DENIED, (cmd, params, ack)
        assert len([a for a in h.gcs.of_type("COMMAND_ACK") if a.command == cmd]) == 1
    assert h.c.mode.number == md.GUIDED
    assert h.command(m.MAV_CMD_DO_CHANGE_SPEED, 1, -1).result == m.MAV_RESULT_ACCEPTED
    assert h.command(m.MAV_CMD_DO_CHANGE_SPEED, 1, -2).result == m.MAV_RESULT_ACCEPTED
    assert h.command(m.MAV_CMD_CONDITION_YAW, 90, 10, 1, 0).result == m.MAV_RESULT_ACCEPTED
    assert h.server.handler_errors == 0


def _upload(h: Harness, items: list) -> int:
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_count_message(1, 1, len(items), 0))
    for _ in range(len(items) + 2):
        h.run(0.1)
        reqs = h.gcs.of_type("MISSION_REQUEST") + h.gcs.of_type("MISSION_REQUEST_INT")
        acks = h.gcs.of_type("MISSION_ACK")
        if acks:
            return acks[-1].type
        if reqs:
            seq = reqs[-1].seq
            h.gcs.clear()
            h.gcs.send(items[seq])
    raise AssertionError("no MISSION_ACK")


def _item(seq, cmd, p1, p2, p3, p4, lat, lon, alt, frame=m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
    return m.MAVLink_mission_item_int_message(
        1, 1, seq, frame, cmd, 0, 1, p1, p2, p3, p4, int(round(lat * 1e7)), int(round(lon * 1e7)), alt, 0
    )


def _fly(items) -> Harness:
    h = Harness()
    h.wait_position()
    assert _upload(h, items) == m.MAV_MISSION_ACCEPTED, h.statustexts()
    assert h.c.set_mode(md.GUIDED)[0] == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10).result == 0
    assert h.until(lambda: h.c.alt_above_home_m() > 9.5, 30)
    assert h.command(m.MAV_CMD_MISSION_START, 0, 0).result == 0
    n = len(items) - 1
    assert h.until(lambda: n in [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")], 120), h.statustexts()
    return h


def test_mavsdk_mission_plugin_items_with_nan_in_unused_fields_are_flown():
    nan = math.nan
    h0 = Harness()
    lat, lon = h0.v.home[0], h0.v.home[1]
    # as MAVSDK's Mission plugin sends them: NaN hold/radius/yaw, DO_CHANGE_SPEED with NaN z
    items = [
        _item(0, m.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, nan, lat, lon, 0),
        _item(1, m.MAV_CMD_NAV_WAYPOINT, nan, nan, 0, nan, lat + 1.0e-4, lon, 10),
        _item(2, m.MAV_CMD_DO_CHANGE_SPEED, 1, 3, -1, 0, 0, 0, nan, frame=m.MAV_FRAME_MISSION),
        _item(3, m.MAV_CMD_NAV_WAYPOINT, nan, nan, 0, nan, lat + 1.0e-4, lon + 1.2e-4, 10),
    ]
    h = _fly(items)
    assert h.c.speed_override_mps == 3.0


def test_qgroundcontrol_items_with_zero_in_unused_fields_are_flown():
    h0 = Harness()
    lat, lon = h0.v.home[0], h0.v.home[1]
    items = [
        _item(0, m.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, lat, lon, 0),
        _item(1, m.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, lat + 1.0e-4, lon, 10),
        _item(2, m.MAV_CMD_DO_CHANGE_SPEED, 1, 4, -1, 0, 0, 0, 0, frame=m.MAV_FRAME_MISSION),
        _item(3, m.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, lat, lon + 1.2e-4, 10),
    ]
    h = _fly(items)
    assert h.c.speed_override_mps == 4.0
