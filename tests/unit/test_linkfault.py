"""Link impairment: parsing of the endpoint's query string, seeded loss/dup/reorder/delay
scheduled on the simulated clock, and the same fate for the same seed whatever the wall."""

from __future__ import annotations

import pytest

from autopilot.mavlink.endpoints import open_transport
from autopilot.mavlink.linkfault import ImpairedTransport, LinkFaults, parse_faults
from autopilot.mavlink.transport import MemoryTransport, TransportError


def test_query_string_is_parsed_and_checked():
    f = parse_faults("loss=0.3&dup=0.1&reorder=0.2&delay_ms=80&seed=7&dir=in")
    assert (f.loss, f.dup, f.reorder, f.delay_ms, f.seed, f.dir) == (0.3, 0.1, 0.2, 80.0, 7, "in")
    assert f.applies("in") and not f.applies("out")
    for bad, match in (
        ("loss=1.5", "probability"),
        ("lose=0.1", "unknown link fault"),
        ("delay_ms=abc", "not a number"),
        ("dir=up", "dir"),
    ):
        with pytest.raises(TransportError, match=match):
            parse_faults(bad)


def test_tcp_endpoint_refuses_link_faults():
    with pytest.raises(TransportError, match="udpin/udpout endpoints only"):
        open_transport("tcpin:127.0.0.1:5999?loss=0.1")


def _run(faults: LinkFaults, n: int = 2000, step_us: int = 20_000):
    """Send n numbered packets out, one per 20 ms poll; return [(release time, payload)]."""
    inner = MemoryTransport()
    t = ImpairedTransport(inner, faults)
    out = []
    now = 0
    for i in range(n + 50):
        seen = len(inner.sent)
        t.advance(now)
        if i < n:
            t.send(i.to_bytes(4, "little"))
        out += [(now, int.from_bytes(b, "little")) for b in inner.sent[seen:]]
        now += step_us
    t.advance(now + 10**7)
    return t, out


def test_loss_and_duplicate_rates_match_the_asked_probabilities():
    t, out = _run(LinkFaults(loss=0.3, dup=0.2, seed=3))
    ids = [p for _, p in out]
    lost = 2000 - len(set(ids))
    dups = len(ids) - len(set(ids))
    assert 0.26 < lost / 2000 < 0.34
    assert 0.16 < dups / len(set(ids)) < 0.24
    assert t.tx.stats.dropped == lost and t.tx.stats.duplicated == dups


def test_delay_and_reorder_are_in_simulated_time():
    _, out = _run(LinkFaults(delay_ms=80, reorder=0.25, reorder_ms=60, seed=1))
    lat = {p: when - p * 20_000 for when, p in out}
    assert set(lat.values()) == {80_000, 140_000}  # 4 and 7 polls of 20 ms
    ids = [p for _, p in out]
    inversions = sum(1 for a, b in zip(ids, ids[1:]) if b < a)
    assert inversions > 300  # later packets overtook the late ones
    assert sorted(ids) == list(range(2000))  # nothing lost


def test_same_seed_same_fate_different_seed_different_fate():
    f = LinkFaults(loss=0.5, dup=0.3, reorder=0.3, delay_ms=40, seed=11)
    assert _run(f)[1] == _run(f)[1]
    assert _run(f)[1] != _run(LinkFaults(loss=0.5, dup=0.3, reorder=0.3, delay_ms=40, seed=12))[1]


def test_incoming_direction_is_impaired_and_counted_as_dropped():
    inner = MemoryTransport()
    t = ImpairedTransport(inner, LinkFaults(loss=0.5, seed=2, dir="in"))
    got = 0
    for i in range(1000):
        t.advance(i * 20_000)
        inner.inject(b"\xfd" + bytes([i % 256]))
        got += len(t.recv(0.0))
        t.send(b"x")
    assert 430 < got < 570
    assert t.dropped == 1000 - got
    assert len(inner.sent) == 1000  # dir=in: the way out is clean
