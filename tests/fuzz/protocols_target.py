"""Coverage-guided fuzz target for the parser and the parameter, mission, command and signing
services: one input is a few messages (drawn by mavgen from the input's bytes) or raw bytes,
fed to one quadcopter's MAVLink server. A crash is an exception escaping a handler, a
well-framed message counted as corrupt, a parameter outside its range or an invalid stored
mission. `one_input` is what atheris calls; tests/fuzz/test_fuzz_corpus.py replays the
saved corpus through it without atheris.

    .venv/bin/python tests/fuzz/protocols_target.py -runs=1000000 tests/fuzz/corpus/protocols
"""

from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.dirname(HERE)]

from mavgen import FOCUS, ByteSource, draw_message, m  # noqa: E402

PROTOCOLS = [c for c in FOCUS if c.id != m.MAVLINK_MSG_ID_HEARTBEAT]
_h = None
mi = None
_t_us = 0


class FuzzFinding(AssertionError):
    pass


def _harness():
    """Imported here, not at the top, so that atheris can instrument the autopilot modules."""
    global _h, mi
    if _h is None:
        from support import Harness

        from autopilot import mission

        mi = mission
        _h = Harness(seed=1)
        _h.run(1.0)
    return _h


def check(h) -> None:
    if h.server.handler_errors:
        raise FuzzFinding(f"{h.server.handler_errors} exceptions escaped a handler")
    for n in h.c.params.names():
        s = h.c.params.spec(n)
        if not s.min <= h.c.params[n] <= s.max:
            raise FuzzFinding(f"{n} = {h.c.params[n]} outside [{s.min}, {s.max}]")
    items = h.c.mission_items
    for i, it in enumerate(items):
        if it.seq != i:
            raise FuzzFinding(f"stored item {i} has seq {it.seq}")
        if i:
            mi.validate_item(it)


def one_input(data: bytes) -> None:
    global _t_us
    h = _harness()
    src = ByteSource(data)
    raw = src.below(8) == 0
    if raw:
        h.transport.inject(data[1:])
    else:
        for _ in range(1 + src.below(4)):
            cls = PROTOCOLS[src.below(len(PROTOCOLS))]
            h.gcs.send(draw_message(src, cls, sysid=h.server.sysid))
            if src.exhausted:
                break
    bad_before = h.server.bad_packets
    _t_us += 20_000
    h.server.poll(_t_us, _t_us * 1e-6)
    h.transport.sent.clear()
    h.gcs._seen = 0
    if not raw and h.server.bad_packets != bad_before:
        raise FuzzFinding("a well-framed message was counted as corrupt")
    check(h)


def main() -> None:
    import atheris

    with atheris.instrument_imports(include=["autopilot"]):  # coverage of the vehicle's own code
        _harness()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
