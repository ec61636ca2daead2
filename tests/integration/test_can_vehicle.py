"""The vehicle's DroneCAN mirror on a python-can virtual bus: what a bus monitor decodes is
what the mixer commanded and what SERVO_OUTPUT_RAW reports, nothing is lost in a minute of
flight, and foreign or malformed frames do not disturb the vehicle."""

from __future__ import annotations

import itertools

import can
import pytest
from support import Harness

from autopilot.can_mirror.buses import open_bus
from autopilot.can_mirror.encoding import TransferDecoder, esc_raw_from_thrust

_names = itertools.count()


@pytest.fixture()
def flying_with_can(request):
    name = f"veh-can-{next(_names)}-{request.node.name}"
    h = Harness(seed=13, extra_params={"CTRL_TYPE": getattr(request, "param", 0)})
    bus = open_bus(f"virtual:{name}")
    mirror = h.v.attach_can(bus)
    listener = can.Bus(interface="virtual", channel=name, preserve_timestamps=True, receive_own_messages=False)
    yield h, mirror, listener
    listener.shutdown()
    mirror.close()


def drain(listener, decoder):
    out = []
    while True:
        msg = listener.recv(timeout=0)
        if msg is None:
            return out
        t = decoder.feed(msg.arbitration_id, bytes(msg.data), extended=msg.is_extended_id, timestamp=msg.timestamp)
        if t is not None:
            out.append(t)


@pytest.mark.parametrize("flying_with_can", [0, 1], indirect=True, ids=["pid", "lqr"])
def test_decoded_esc_commands_equal_the_mixer_outputs_and_servo_output_raw(flying_with_can):
    h, mirror, listener = flying_with_can
    h.takeoff(6.0)
    outputs = {}  # sim time (s) -> motor outputs of that tick
    h.v.add_task("record_outputs", 400, lambda now_us: outputs.__setitem__(round(now_us / 1e6, 6), list(h.c.outputs)))
    dec = TransferDecoder()
    drain(listener, dec)
    h.gcs.clear()
    h.run(2.0)
    raws = [t for t in drain(listener, dec) if t.short_type == "RawCommand"]
    assert len(raws) >= 790
    checked = 0
    for t in raws:
        key = round(t.timestamp, 6)
        if key in outputs:
            assert list(t.esc_raw) == [esc_raw_from_thrust(o) for o in outputs[key]]
            checked += 1
    assert checked > 700
    servo = h.gcs.of_type("SERVO_OUTPUT_RAW")
    assert servo
    by_time = {round(t.timestamp, 6): t for t in raws}
    matched = 0
    for s in servo:
        t = by_time.get(round(s.time_usec * 1e-6, 6))
        if t is None:
            continue
        pwm = [s.servo1_raw, s.servo2_raw, s.servo3_raw, s.servo4_raw]
        assert [round((p - 1000) / 1000, 3) for p in pwm] == pytest.approx(t.esc_thrust, abs=1.5e-3)
        matched += 1
    assert matched >= 3


def test_a_minute_of_flight_loses_and_reorders_no_transfer(flying_with_can):
    h, mirror, listener = flying_with_can
    h.takeoff(5.0)
    dec = TransferDecoder()
    drain(listener, dec)
    ids, status = [], []
    for _ in range(60):
        h.run(1.0)
        for t in drain(listener, dec):
            if t.short_type == "RawCommand":
                ids.append(t.transfer_id)
            elif t.short_type == "NodeStatus":
                status.append(t)
    assert len(ids) == 60 * 400
    assert all((b - a) % 32 == 1 for a, b in zip(ids, ids[1:]))
    assert 59 <= len(status) <= 61 and status[-1].source_node == 10
    assert mirror.errors == 0


def test_foreign_and_malformed_frames_do_not_disturb_the_vehicle(flying_with_can):
    h, mirror, listener = flying_with_can
    h.takeoff(6.0)
    for i in range(50):
        listener.send(can.Message(arbitration_id=0x1000 + i, is_extended_id=False, data=b"\x01\x02"))
        listener.send(can.Message(arbitration_id=(1030 << 8) | 42, is_extended_id=True, data=b"\x00\x00\xc0"))
        listener.send(can.Message(arbitration_id=0x18FFFF55, is_extended_id=True, data=bytes(range(8))))
    h.run(3.0)
    assert mirror.frames_received >= 150
    assert mirror.malformed_frames + mirror.foreign_frames >= 150
    assert h.c.armed and abs(-h.v.x[2] - 6.0) < 0.6
