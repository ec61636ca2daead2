"""Coverage-guided fuzz target for the parser and the parameter, mission, command and signing
services: one input is a few messages (drawn by mavgen from the input's bytes) or raw bytes,
fed to a freshly built quadcopter's MAVLink server. A crash is an exception escaping a
handler, a well-framed message counted as corrupt, a parameter outside its range or an
invalid stored mission. `one_input` is what atheris calls; tests/fuzz/test_fuzz_corpus.py
replays the saved corpus through it without atheris.

Every input starts from the same new vehicle (about 2 ms): with one vehicle kept across
inputs, the first fuzzed SETUP_SIGNING that set a key made the vehicle ignore every later
unsigned input, so most of a run exercised nothing but the signature check, and a finding
depended on the inputs before it and could not be replayed from its own file.

    .venv/bin/python tests/fuzz/protocols_target.py -max_len=512 -runs=1000000 CORPUS_DIR

Kept corpus: tests/fuzz/corpus/protocols, minimised with libFuzzer's `-merge=1 NEW_DIR
CORPUS_DIR...` (merge re-executes argv[0], so run it through an executable wrapper). The
run of 2026-12-17: 1 039 031 inputs or more (two processes resumed from the corpus in chunks:
500 000, and 539 031 counted to the last status line before it was stopped; 1 744 of them
replays of the corpus at chunk starts), 0 findings;
merged corpus 312 files (15 KB), 795 coverage edges, 1718 features.
"""

from __future__ import annotations

import gc
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.dirname(HERE)]

from mavgen import FOCUS, ByteSource, draw_message, m  # noqa: E402

PROTOCOLS = [c for c in FOCUS if c.id != m.MAVLINK_MSG_ID_HEARTBEAT]
POLL_US = 20_000  # one MAVLink poll of the vehicle (50 Hz), in simulated microseconds
# modules that only build the SITL vehicle and its tables: not instrumented (each input pays
# for building a vehicle, and their coverage says nothing about the protocols)
BUILD_ONLY = [
    "autopilot.sitl",
    "autopilot.sitl.base",
    "autopilot.sitl.can_attach",
    "autopilot.sitl.copter",
    "autopilot.sitl.pacer",
    "autopilot.sitl.runner",
    "autopilot.sitl.scheduler",
    "autopilot.sitl.sim_params",
    "autopilot.sitl.vehicles",
    "autopilot.stack_params",
    "autopilot.vehicles.copter.params",
]
_new = None  # support.Harness, imported late (see _imports)
mi = None
_defaults: dict[str, float] = {}


class FuzzFinding(AssertionError):
    pass


def _imports() -> None:
    """Imported here, not at the top, so that atheris can instrument the autopilot modules."""
    global _new, mi, _defaults
    if _new is None:
        from support import Harness

        from autopilot import mission

        mi = mission
        _new = Harness
        _defaults = Harness(seed=1).c.params.group("")


def check(h) -> None:
    if h.server.handler_errors:
        raise FuzzFinding(f"{h.server.handler_errors} exceptions escaped a handler")
    values = h.c.params.group("")
    if values != _defaults:  # only the changed ones can be out of range (NaN != NaN is changed)
        for n, v in values.items():
            if v != _defaults.get(n):
                s = h.c.params.spec(n)
                if not s.min <= v <= s.max:
                    raise FuzzFinding(f"{n} = {v} outside [{s.min}, {s.max}]")
    items = h.c.mission_items
    for i, it in enumerate(items):
        if it.seq != i:
            raise FuzzFinding(f"stored item {i} has seq {it.seq}")
        if i:
            mi.validate_item(it)


def one_input(data: bytes) -> None:
    _imports()
    h = _new(seed=1)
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
    h.server.poll(POLL_US, POLL_US * 1e-6)
    if not raw and h.server.bad_packets != bad_before:
        raise FuzzFinding("a well-framed message was counted as corrupt")
    check(h)


def main() -> None:
    import atheris

    # coverage of the vehicle's own code, less what only builds the vehicle for each input
    with atheris.instrument_imports(include=["autopilot"], exclude=BUILD_ONLY):
        _imports()
    gc.freeze()  # the modules and tables stay: the collector need not walk them per input
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
