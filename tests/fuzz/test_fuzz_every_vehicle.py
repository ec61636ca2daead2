"""20 000 random, well-framed messages of every dialect type (NaN, +-inf, huge, negative and
boundary values in every field) to every vehicle in flight, in simulated time. The vehicle
must refuse all of it without an exception, answer every COMMAND_LONG/COMMAND_INT exactly
once, keep every parameter as it was (and in range), keep a valid mission store, and fly as
its twin flies without the fuzz (same seed, same start), within 1 m."""

from __future__ import annotations

import collections
import math

import pytest
from mavgen import RandomSource, addressed, draw_message
from support import Harness, m

from autopilot import mission as mi
from autopilot.frames import geodetic_to_ne

MESSAGES = 20_000
PER_STEP = 25  # messages injected before each 20 ms step: 16 s of flight
STEP_S = 0.02
PLANTS = ("quadcopter", "airship", "dora", "b747")


def _airborne(h: Harness, plant: str) -> None:
    """Into the vehicle's steady flight: a 10 m hover (quadcopter, DORA), a 6 m LOITER
    (airship), the cruise it boots in (747)."""
    if plant.startswith("b747"):
        h.run(2.0)
        return
    h.wait_position()
    mode = h.c.role("GUIDED") if plant == "quadcopter" else h.c.role("LOITER")
    assert h.c.set_mode(mode)[0] == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    alt = 6.0 if plant == "airship" else 10.0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, alt).result == 0
    assert h.until(lambda: h.c.alt_above_home_m() > alt - 0.5, 60), "never reached the hover height"
    h.run(3.0)


def _distance_m(a, b) -> float:
    n, e = geodetic_to_ne(a[0], a[1], b[0], b[1])
    return math.sqrt(n * n + e * e + (a[2] - b[2]) ** 2)


def _mission_valid(c) -> str | None:
    items = c.mission_items
    if not items:
        return "no home item"
    for i, it in enumerate(items):
        if it.seq != i:
            return f"item {i} has seq {it.seq}"
        if i:
            try:
                mi.validate_item(it)
            except mi.MissionItemError as exc:
                return f"stored item is invalid: {exc}"
    if not 0 <= c.mission_current < len(items):
        return f"current {c.mission_current} outside the mission"
    return None


@pytest.mark.parametrize("plant", PLANTS)
def test_fuzzed_messages_are_refused_and_the_vehicle_flies_as_its_twin(plant):
    h, twin = Harness(plant=plant, seed=3), Harness(plant=plant, seed=3)
    _airborne(h, plant)
    _airborne(twin, plant)
    params = {n: h.c.params[n] for n in h.c.params.names()}
    src = RandomSource(14)
    sent_cmds: collections.Counter = collections.Counter()
    acks: collections.Counter = collections.Counter()
    types_sent: set[str] = set()
    worst = 0.0
    h.gcs.clear()
    for _step in range(MESSAGES // PER_STEP):
        for _ in range(PER_STEP):
            msg = draw_message(src, sysid=h.server.sysid)
            types_sent.add(msg.get_type())
            if addressed(msg, h.server.sysid):
                if msg.get_type() in ("COMMAND_LONG", "COMMAND_INT"):
                    sent_cmds[msg.command] += 1
                elif msg.get_type() == "SET_MODE":
                    sent_cmds[m.MAV_CMD_DO_SET_MODE] += 1
            h.gcs.send(msg)
        h.v.run_for(STEP_S)
        twin.v.run_for(STEP_S)
        for a in h.gcs.pump():
            if a.get_type() == "COMMAND_ACK":
                acks[a.command] += 1
        h.gcs.received.clear()
        worst = max(worst, _distance_m(h.v.truth_geodetic(), twin.v.truth_geodetic()))
    assert len(types_sent) == len({c.msgname for c in m.mavlink_map.values()}), "not every type was sent"
    assert h.server.handler_errors == 0, "an exception escaped a handler"
    assert h.server.bad_packets == 0, "a well-framed message was counted as corrupt"
    missing = {c: n - acks[c] for c, n in sent_cmds.items() if acks[c] != n}
    extra = {c: acks[c] for c in acks if c not in sent_cmds}
    assert not missing and not extra, f"COMMAND_ACKs not one per command: {missing} {extra}"
    changed = {n: (v, h.c.params[n]) for n, v in params.items() if h.c.params[n] != v}
    assert not changed, f"parameters changed by fuzz: {changed}"
    for n in h.c.params.names():
        s = h.c.params.spec(n)
        assert s.min <= h.c.params[n] <= s.max
    assert _mission_valid(h.c) is None, _mission_valid(h.c)
    assert h.c.armed and h.c.mode.number == twin.c.mode.number
    print(
        f"{plant}: {MESSAGES} messages, {sum(sent_cmds.values())} commands acked once each, "
        f"worst distance from the twin {worst:.3f} m"
    )
    assert worst < 1.0
