"""Link faults are scheduled on the simulated clock: with loss, duplication, reordering and
latency on the endpoint, the same seed and GCS script give the same tlog byte for byte at
any speedup, and another seed gives another one."""

from __future__ import annotations

from support import MemoryGcs, m

from autopilot.mavlink.linkfault import ImpairedTransport, LinkFaults
from autopilot.mavlink.transport import MemoryTransport
from autopilot.sitl.pacer import Pacer
from autopilot.sitl.runner import Runner, RunOptions, attach_mavlink
from autopilot.sitl.tlog_recorder import TlogRecorder
from autopilot.sitl.vehicles import vehicle_class


def impaired_flight(path: str, speedup: float, seed: int) -> ImpairedTransport:
    v = vehicle_class("quadcopter")(seed=9)
    inner = MemoryTransport()
    t = ImpairedTransport(inner, LinkFaults(loss=0.3, dup=0.2, reorder=0.2, delay_ms=80, seed=seed))
    pacer = Pacer(speedup)
    server = attach_mavlink(v, [t], pacer)
    gcs = MemoryGcs(inner)
    cmds = [
        m.MAVLink_command_long_message(1, 1, m.MAV_CMD_DO_SET_MODE, 0, 1, 4, 0, 0, 0, 0, 0),
        m.MAVLink_command_long_message(1, 1, m.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
        m.MAVLink_command_long_message(1, 1, m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 5),
    ]
    # each command three times, 100 ms apart, so that the loss does not decide the flight
    script = {4_000_000 + 300_000 * i + 100_000 * k: c for i, c in enumerate(cmds) for k in range(3)}
    script.update({1_000_000 * s: m.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3) for s in range(14)})

    def gcs_script(now_us: int) -> None:
        msg = script.get(now_us)
        if msg is not None:
            gcs.send(msg)

    v.add_task("script", 50, gcs_script)
    rec = TlogRecorder(server, path)
    runner = Runner(v, server, pacer, RunOptions(speedup, duration_s=12.0))
    runner.closers.append(rec.close)
    runner.run()
    assert v.stack.armed  # the script got through the faults
    return t


def test_same_seed_same_tlog_at_any_speedup_with_faults_on(tmp_path):
    fast, paced, other = (str(tmp_path / n) for n in ("fast.tlog", "paced.tlog", "other.tlog"))
    t = impaired_flight(fast, 0, seed=4)
    impaired_flight(paced, 25.0, seed=4)
    a, b = open(fast, "rb").read(), open(paced, "rb").read()
    assert len(a) > 20_000 and a == b
    assert t.rx.stats.dropped > 0 and t.rx.stats.duplicated > 0 and t.tx.stats.reordered > 0
    impaired_flight(other, 0, seed=5)
    assert open(other, "rb").read() != a
