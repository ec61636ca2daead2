"""DroneCAN encoding of the actuator mirror, checked by decoding with dronecan."""

from __future__ import annotations

import math

import dronecan
import pytest

from autopilot.can_mirror import encoding as enc


def test_data_type_ids_and_priorities_are_the_dsdl_and_ardupilot_ones():
    assert (enc.RAW_COMMAND_DTID, enc.ARRAY_COMMAND_DTID, enc.NODE_STATUS_DTID) == (1030, 1010, 341)
    assert (enc.PRIORITY_ESC, enc.PRIORITY_ACTUATOR, enc.PRIORITY_NODE_STATUS) == (7, 8, 31)


def test_esc_scaling_is_ardupilots_truncation_of_8191_times_thrust():
    assert [enc.esc_raw_from_thrust(t) for t in (0.0, 0.5, 0.6, 1.0)] == [0, 4095, 4914, 8191]
    assert enc.esc_raw_from_thrust(-0.2) == 0 and enc.esc_raw_from_thrust(1.7) == 8191
    assert enc.thrust_from_esc_raw(8191) == 1.0
    with pytest.raises(enc.EncodingError, match="nan"):
        enc.esc_raw_from_thrust(math.nan)


def test_raw_command_of_four_escs_is_one_frame_and_round_trips():
    e = enc.TransferEncoder(node_id=10)
    frames = e.encode(enc.raw_command([0.5, 0.6, 0.7, 1.0]), enc.PRIORITY_ESC)
    assert len(frames) == 1 and len(frames[0].data) == 8  # 4 x 14 bits = 7 bytes + tail byte
    f = frames[0]
    assert f.can_id == (7 << 24) | (1030 << 8) | 10
    assert enc.tail_byte(f.data) == enc.TailByte(True, True, False, 0)
    (t,) = enc.decode_frames(frames)
    assert (t.data_type, t.source_node, t.transfer_id, t.priority) == ("uavcan.equipment.esc.RawCommand", 10, 0, 7)
    assert t.esc_raw == (4095, 4914, 5733, 8191)
    assert t.esc_thrust[3] == 1.0 and t.esc_thrust[0] == pytest.approx(0.5, abs=2e-4)


def test_raw_command_of_twenty_escs_is_multi_frame_with_crc():
    frames = enc.TransferEncoder().encode(enc.raw_command([i / 19 for i in range(20)]), enc.PRIORITY_ESC)
    assert len(frames) == 6  # 35 bytes + 2 CRC bytes, 7 per frame
    (t,) = enc.decode_frames(frames)
    assert t.esc_raw == tuple(enc.esc_raw_from_thrust(i / 19) for i in range(20))
    with pytest.raises(enc.EncodingError, match="at most 20"):
        enc.raw_command([0.1] * 21)


def test_array_command_is_multi_frame_with_toggle_crc_and_reassembly():
    e = enc.TransferEncoder(node_id=33)
    (msg,) = enc.array_commands([0.25, -0.5, 1.0, 0.0, 0.75])
    frames = e.encode(msg, enc.PRIORITY_ACTUATOR)
    # 5 commands x 4 bytes = 20 payload bytes + 2 CRC bytes = 22 -> 7 + 7 + 7 + 1
    assert [len(f.data) for f in frames] == [8, 8, 8, 2]
    tails = [enc.tail_byte(f.data) for f in frames]
    assert [t.start_of_transfer for t in tails] == [True, False, False, False]
    assert [t.end_of_transfer for t in tails] == [False, False, False, True]
    assert [t.toggle for t in tails] == [False, True, False, True]
    assert {t.transfer_id for t in tails} == {0}
    # the first two bytes are the transfer CRC: CRC-16-CCITT of the payload, seeded with the
    # data type signature (dronecan's base_crc)
    payload = b"".join(f.data[:-1] for f in frames)
    crc = payload[0] | payload[1] << 8
    assert crc == dronecan.dsdl.common.crc16_from_bytes(payload[2:], initial=enc.ARRAY_COMMAND.base_crc)
    (t,) = enc.decode_frames(frames)
    assert (t.data_type_id, t.source_node, t.frame_count, t.priority) == (1010, 33, 4, 8)
    assert t.actuators == ((1, 0, 0.25), (2, 0, -0.5), (3, 0, 1.0), (4, 0, 0.0), (5, 0, 0.75))


def test_corrupt_or_incomplete_multi_frame_transfers_are_refused():
    (msg,) = enc.array_commands([0.25, -0.5, 1.0])
    frames = enc.TransferEncoder().encode(msg, enc.PRIORITY_ACTUATOR)
    bad = list(frames)
    bad[1] = enc.Frame(bad[1].can_id, bytes([bad[1].data[0] ^ 0x01]) + bad[1].data[1:])
    with pytest.raises(enc.MalformedTransferError, match="CRC mismatch"):
        enc.decode_frames(bad)
    with pytest.raises(enc.MalformedTransferError, match="not finished"):
        enc.decode_frames(frames[:-1])
    with pytest.raises(enc.MalformedTransferError, match="did not start"):
        enc.decode_frames(frames[1:])
    d = enc.TransferDecoder()
    for f in bad:
        assert d.feed(f.can_id, f.data) is None
    assert d.malformed == 1 and "CRC" in d.last_problem


def test_array_commands_split_at_15_actuators_with_1_based_ids_and_clamping():
    msgs = enc.array_commands([0.1] * 16 + [3.0], first_actuator_id=1)
    assert [len(m.commands) for m in msgs] == [15, 2]
    (t,) = enc.decode_frames(enc.TransferEncoder().encode(msgs[1], enc.PRIORITY_ACTUATOR))
    assert [a[0] for a in t.actuators] == [16, 17] and t.actuators[1][2] == 1.0
    with pytest.raises(enc.EncodingError, match="servo 2"):
        enc.array_commands([0.0, math.inf])


def test_node_status_round_trip():
    frames = enc.TransferEncoder(node_id=125).encode(
        enc.node_status(3600, enc.HEALTH_WARNING, enc.MODE_OPERATIONAL, 0xBEEF), enc.PRIORITY_NODE_STATUS
    )
    assert len(frames) == 1 and len(frames[0].data) == 8
    (t,) = enc.decode_frames(frames)
    assert t.data_type == "uavcan.protocol.NodeStatus" and t.source_node == 125 and t.priority == 31
    assert t.values == {
        "uptime_sec": 3600,
        "health": 1,
        "mode": 0,
        "sub_mode": 0,
        "vendor_specific_status_code": 0xBEEF,
    }


def test_transfer_ids_increment_mod_32_per_data_type():
    e = enc.TransferEncoder()
    raw_ids = [enc.tail_byte(e.encode(enc.raw_command([0.1]), 7)[0].data).transfer_id for _ in range(70)]
    assert raw_ids == [k % 32 for k in range(70)]
    # another data type has its own counter
    assert enc.tail_byte(e.encode(enc.node_status(0), 31)[0].data).transfer_id == 0
    assert e.next_transfer_id(enc.RAW_COMMAND_DTID) == 70 % 32


def test_node_id_is_validated():
    e = enc.TransferEncoder(1)
    e.node_id = 127
    for bad in (0, 128, -1, 2.5, True):
        with pytest.raises(enc.EncodingError, match="1..127"):
            e.node_id = bad


def test_frame_bits_worst_case_stuffing():
    assert enc.frame_bits(8) == 160
    assert enc.frame_bits(0) == 67 + 13
    with pytest.raises(ValueError):
        enc.frame_bits(9)


def test_check_frame_names_what_is_wrong():
    assert enc.check_frame(0x123, b"\xc0", extended=False).startswith("11-bit")
    assert "without data" in enc.check_frame(0x1000, b"")
    assert enc.check_frame(0x1000, b"\xc0", remote=True).startswith("remote")
    assert enc.check_frame(0x1000, b"\xc0") is None


def test_unknown_data_type_is_counted_not_raised():
    d = enc.TransferDecoder()
    can_id = (16 << 24) | (12345 << 8) | 20  # message type id 12345 is not defined
    assert d.feed(can_id, b"\x01\xc0") is None
    assert d.unknown_type == 1 and "12345" in d.last_problem
