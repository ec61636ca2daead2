"""The DroneCAN mirror of every vehicle that has one (the quadcopter's own tests are in
test_can_vehicle.py): motors decode as RawCommand and servos as ArrayCommand with the values
SERVO_OUTPUT_RAW reports on the same tick (motors first, then servos, in channel order), no
transfer is lost or reordered, and NodeStatus comes from CAN_NODE_ID."""

from __future__ import annotations

import itertools

import can
import pytest
from support import Harness

from autopilot.can_mirror.buses import open_bus
from autopilot.can_mirror.encoding import TransferDecoder
from autopilot.sitl.vehicles import PLANTS, vehicle_class

_names = itertools.count()
PLANTS_WITH_CAN = sorted(p for p in PLANTS if p != "quadcopter" and hasattr(vehicle_class(p), "attach_can"))


def _drain(listener, decoder) -> list:
    out = []
    while (msg := listener.recv(timeout=0)) is not None:
        t = decoder.feed(msg.arbitration_id, bytes(msg.data), extended=msg.is_extended_id, timestamp=msg.timestamp)
        if t is not None:
            out.append(t)
    return out


@pytest.fixture(params=PLANTS_WITH_CAN)
def vehicle_on_can(request):
    name = f"every-can-{next(_names)}"
    h = Harness(plant=request.param, seed=5)
    mirror = h.v.attach_can(open_bus(f"virtual:{name}"))
    listener = can.Bus(interface="virtual", channel=name, preserve_timestamps=True, receive_own_messages=False)
    h.until(lambda: h.c.est.position_ok, 30)
    h.c.set_role("GUIDED")
    h.c.arm()
    h.c.takeoff(5.0)  # airships climb; the 747 is airborne and refuses it
    yield h, mirror, listener
    listener.shutdown()
    mirror.close()


def test_decoded_actuators_equal_servo_output_raw_on_the_same_tick(vehicle_on_can):
    h, mirror, listener = vehicle_on_can
    dec = TransferDecoder()
    _drain(listener, dec)
    h.gcs.clear()
    h.run(6.0)  # SERVO_OUTPUT_RAW streams at 2 Hz by default
    transfers = _drain(listener, dec)
    raw = [t for t in transfers if t.short_type == "RawCommand"]
    n_motors = len(raw[0].esc_raw) if raw else 0
    by_tick: dict[float, list[float]] = {}
    for t in transfers:  # channel values per tick: motors, then servos by id
        row = by_tick.setdefault(round(t.timestamp, 6), [None] * 16)
        if t.short_type == "RawCommand":
            row[: len(t.esc_thrust)] = t.esc_thrust
        elif t.short_type == "ArrayCommand":
            for actuator_id, _kind, value in t.actuators:
                row[n_motors + actuator_id - 1] = value
    matched = 0
    for s in h.gcs.of_type("SERVO_OUTPUT_RAW"):
        row = by_tick.get(round(s.time_usec * 1e-6, 6))
        if row is None:
            continue
        pwm = [getattr(s, f"servo{i + 1}_raw") for i in range(16)]
        for ch, value in enumerate(row):
            if value is None:
                continue
            expect = (pwm[ch] - 1000) / 1000 if ch < n_motors else (pwm[ch] - 1500) / 500
            assert value == pytest.approx(expect, abs=2.5e-3), f"channel {ch + 1} at t={s.time_usec}"
        matched += 1
    assert matched >= 10
    assert any(v not in (None, 0.0) for row in by_tick.values() for v in row), "all actuators idle"


def test_ten_seconds_lose_and_reorder_no_transfer(vehicle_on_can):
    h, mirror, listener = vehicle_on_can
    dec = TransferDecoder()
    _drain(listener, dec)
    streams: dict[str, list[int]] = {}
    status = []
    for _ in range(10):
        h.run(1.0)
        for t in _drain(listener, dec):
            if t.short_type == "NodeStatus":
                status.append(t)
            else:
                streams.setdefault(t.short_type, []).append(t.transfer_id)
    rate = h.v.params["CAN_ESC_RATE"]
    assert streams
    for kind, ids in streams.items():
        assert abs(len(ids) - 10 * rate) <= 1, kind
        assert all((b - a) % 32 == 1 for a, b in zip(ids, ids[1:])), kind
    assert 9 <= len(status) <= 11 and status[-1].source_node == h.v.params["CAN_NODE_ID"]
    assert mirror.errors == 0
