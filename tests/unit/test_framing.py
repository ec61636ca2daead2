"""autopilot/mavlink/framing.py packs the bytes pymavlink packs: every message class of the
dialect with random field values, with zeros at the end of the payload (MAVLink 2 truncation),
all zeros (one byte kept), the sequence number wrapping and the 24-bit message ids; and a
vehicle's own stream, every frame of which is re-packed by pymavlink for comparison."""

from __future__ import annotations

import random
import struct

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink2
from support import Harness

from autopilot.mavlink import framing
from autopilot.mavlink.transport import MemoryTransport

CLASSES = sorted(mavlink2.mavlink_map.values(), key=lambda c: c.id)
INT_RANGES = {
    "int8_t": (-128, 127),
    "uint8_t": (0, 255),
    "uint8_t_mavlink_version": (0, 255),
    "int16_t": (-(2**15), 2**15 - 1),
    "uint16_t": (0, 2**16 - 1),
    "int32_t": (-(2**31), 2**31 - 1),
    "uint32_t": (0, 2**32 - 1),
    "int64_t": (-(2**63), 2**63 - 1),
    "uint64_t": (0, 2**64 - 1),
}


def _value(rng: random.Random, ftype: str, zero: bool):
    if ftype in ("float", "double"):
        return 0.0 if zero else rng.choice([rng.uniform(-1e6, 1e6), rng.uniform(-1, 1), float(rng.randint(-5, 5))])
    lo, hi = INT_RANGES[ftype]
    return 0 if zero else rng.choice([rng.randint(lo, hi), lo, hi, rng.randint(0, 3)])


def _message(cls, rng: random.Random, mode: str):
    """`mode`: "random" (any value, zeros now and then), "zeros" (all zero) or "tail" (random,
    but the last field in wire order zero, so the payload ends in zeros)."""
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))
    last = cls.ordered_fieldnames[-1]
    kw = {}
    for name, ftype in zip(cls.fieldnames, cls.fieldtypes, strict=True):
        zero = mode == "zeros" or (mode == "tail" and name == last) or rng.random() < 0.15
        n = lengths[name]
        if ftype == "char":
            k = 0 if zero else rng.randint(1, n if n else 1)
            kw[name] = bytes(rng.randint(32, 126) for _ in range(k))
        elif n:
            kw[name] = [_value(rng, ftype, zero or rng.random() < 0.2) for _ in range(n)]
        else:
            kw[name] = _value(rng, ftype, zero)
    return cls(**kw)


def _pymavlink(msg, seq: int, sysid: int, compid: int) -> bytes:
    enc = mavlink2.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    enc.seq = seq
    return bytes(msg.pack(enc))


@pytest.mark.parametrize("mode", ["random", "zeros", "tail"])
def test_every_message_class_packs_to_pymavlinks_bytes(mode):
    rng = random.Random(16)
    rounds = 6 if mode == "random" else 1
    for cls in CLASSES:
        for _ in range(rounds):
            msg = _message(cls, rng, mode)
            seq, sysid, compid = rng.randint(0, 255), rng.randint(1, 255), rng.randint(0, 255)
            assert framing.frame_v2(msg, seq, sysid, compid) == _pymavlink(msg, seq, sysid, compid), cls.msgname


def test_truncation_edge_cases():
    # all zero: one payload byte is kept
    beat = mavlink2.MAVLink_heartbeat_message(0, 0, 0, 0, 0, 0)
    frame = framing.frame_v2(beat, 0, 1, 1)
    assert frame[1] == 1 and frame[10] == 0 and len(frame) == 10 + 1 + 2
    assert frame == _pymavlink(beat, 0, 1, 1)
    # zeros in the middle stay, only the tail goes
    att = mavlink2.MAVLink_attitude_message(0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0)
    frame = framing.frame_v2(att, 7, 1, 1)
    assert frame[1] == 12 and frame == _pymavlink(att, 7, 1, 1)  # time (4) + roll (4) + pitch (4)
    # nothing to cut: the full 28 bytes
    att = mavlink2.MAVLink_attitude_message(1, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    assert framing.frame_v2(att, 255, 1, 1)[1] == 28
    # a message id above 255 (and its CRC_EXTRA)
    ver = mavlink2.MAVLink_autopilot_version_message(1, 2, 3, 4, 5, [1] * 8, [0] * 8, [0] * 8, 0, 0, 9)
    frame = framing.frame_v2(ver, 3, 1, 1)
    assert struct.unpack_from("<HB", frame, 7) == (mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0)
    assert frame == _pymavlink(ver, 3, 1, 1)
    assert framing.frame_v2(mavlink2.MAVLink_open_drone_id_arm_status_message(1, b"x"), 0, 1, 1) == _pymavlink(
        mavlink2.MAVLink_open_drone_id_arm_status_message(1, b"x"), 0, 1, 1
    )


def test_a_bad_field_raises_as_pymavlink_does():
    short = mavlink2.MAVLink_battery_status_message(0, 0, 0, 0, [1, 2], 0, 0, 0, 0)  # 2 of 10 voltages
    with pytest.raises(IndexError):
        _pymavlink(short, 0, 1, 1)
    with pytest.raises(IndexError):
        framing.frame_v2(short, 0, 1, 1)
    big = mavlink2.MAVLink_attitude_message(2**40, 0, 0, 0, 0, 0, 0)  # uint32 overflow
    with pytest.raises(struct.error):
        framing.frame_v2(big, 0, 1, 1)


def test_a_vehicles_stream_is_what_pymavlink_would_have_sent():
    """Every frame a flying vehicle sends (telemetry, parameters, STATUSTEXT, ACKs) re-packed by
    pymavlink with the frame's own sequence number gives the same bytes, and the sequence
    numbers count up by one, wrapping at 256."""
    h = Harness()
    link = h.server.links[0]
    t: MemoryTransport = link.transport
    h.gcs.send(mavlink2.MAVLink_param_request_list_message(1, 1))
    h.gcs.send(mavlink2.MAVLink_command_long_message(1, 1, mavlink2.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0))
    h.run(8.0)
    parser = mavlink2.MAVLink(None)
    types, seqs = set(), []
    assert len(t.sent) > 400  # the sequence number wraps
    for data in t.sent:
        (msg,) = parser.parse_buffer(data)
        types.add(msg.get_type())
        seqs.append(msg.get_seq())
        assert _pymavlink(msg, msg.get_seq(), msg.get_srcSystem(), msg.get_srcComponent()) == data, msg.get_type()
    assert all((b - a) % 256 == 1 for a, b in zip(seqs, seqs[1:]))
    assert {"HEARTBEAT", "ATTITUDE", "PARAM_VALUE", "AUTOPILOT_VERSION", "COMMAND_ACK", "SYS_STATUS"} <= types
    assert link.mav.seq == (seqs[-1] + 1) % 256  # pymavlink's counter kept for signed frames


def test_without_fastcrc_the_python_crc_gives_the_same_frames(monkeypatch):
    rng = random.Random(5)
    msgs = [_message(cls, rng, "random") for cls in CLASSES[:40]]
    fast = [framing.frame_v2(msg, 9, 1, 1) for msg in msgs]
    monkeypatch.setattr(framing, "_crc16", framing._crc_python)
    assert [framing.frame_v2(msg, 9, 1, 1) for msg in msgs] == fast


def test_a_light_message_frames_as_the_pymavlink_message_it_stands_for():
    rng = random.Random(7)
    for cls in CLASSES:
        lite = framing.light(cls)
        for mode in ("random", "zeros", "tail"):
            msg = _message(cls, rng, mode)
            kw = {name: getattr(msg, f"_{name}_raw", getattr(msg, name)) for name in cls.fieldnames}
            one = lite(**kw)
            assert one.get_type() == cls.msgname
            assert framing.frame_v2(one, 4, 2, 3) == _pymavlink(msg, 4, 2, 3), cls.msgname
            assert _pymavlink(one.to_pymavlink(), 4, 2, 3) == _pymavlink(msg, 4, 2, 3), cls.msgname
    # positional arguments and the defaults of the extension fields, as pymavlink's constructor
    bat = framing.light(mavlink2.MAVLink_battery_status_message)(0, 1, 2, 300, [4000] * 10, 5, 6, 7, 80)
    ref = mavlink2.MAVLink_battery_status_message(0, 1, 2, 300, [4000] * 10, 5, 6, 7, 80)
    assert bat.voltages_ext == (0, 0, 0, 0) and framing.frame_v2(bat, 0, 1, 1) == _pymavlink(ref, 0, 1, 1)
    with pytest.raises(TypeError):
        framing.light(mavlink2.MAVLink_attitude_message)(1, 2, 3)  # missing fields, as pymavlink


def test_pymavlink_constructors_take_the_fields_in_fieldnames_order():
    """What framing.light relies on to take the same arguments."""
    import inspect

    for cls in CLASSES:
        assert list(inspect.signature(cls.__init__).parameters)[1:] == cls.fieldnames, cls.msgname
