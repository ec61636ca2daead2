"""Same seed and inputs -> the same telemetry, byte for byte; another seed -> different."""

from __future__ import annotations

from support import Harness

from autopilot.vehicles.copter import modes as md


def flight_bytes(seed: int) -> bytes:
    h = Harness(seed=seed)
    h.wait_position()
    h.c.set_mode(md.GUIDED)
    h.c.arm()
    h.c.takeoff(6.0)
    h.run(10.0)
    return b"".join(h.transport.sent)


def test_same_seed_gives_identical_telemetry():
    a, b = flight_bytes(3), flight_bytes(3)
    assert len(a) > 10_000
    assert a == b


def test_different_seed_gives_different_telemetry():
    assert flight_bytes(3) != flight_bytes(4)
