"""Flood benchmark (issue 13, point 5): does a flood take the vehicle's loop down?

Runs a quadcopter process on udpin:127.0.0.1:PORT at --speedup, a pymavlink GCS that asks
PARAM_REQUEST_READ (a new index each time, so answers match requests) every 0.6 s wall, with no
retries, and one flooder process that sends as fast as it can for --seconds (bounded by
--max-datagrams). Phases (--phases, in order): `quiet` (no flood), `decoy` (the same junk flood
sent to another socket that nobody reads: the vehicle's socket is untouched, so what pacing
loses here is the CPU the flooder takes on this machine, not the vehicle's receive path), `junk`
(raw junk datagrams, not MAVLink, to the vehicle's port) and `valid` (MAVLink HEARTBEATs from
sysid 200). After a warm-up (until the RSS holds), for each phase it prints: the flood rate
reached, the pacing ratio (vehicle seconds per wall second over the asked speedup, from the
time_boot_ms the GCS receives), the vehicle's CPU per simulated second, PARAM_REQUEST_READ
answered within 2 s and the latencies, the vehicle's RSS growth, SYS_STATUS drop_rate_comm
(median and max over the phase) and errors_comm (uint16, wraps), the load, and whether issue
13's goals hold (pacing within 10 %, every request answered within 2 s, RSS growth < 10 MB,
drops counted), with the time the vehicle's main thread waited for a CPU (schedstat: what the
machine, not the vehicle, costs it). With --repeat N the phases run N rounds in turn and the
medians follow; each flood's pacing is also given relative to the decoy phase of its round, the
share of pacing the vehicle's own receive path loses once the flooder's CPU is set aside (on a
2-core machine the flooder takes one core, which no code in the vehicle can win back). Both the
absolute and the relative figure are printed. Loopback only, bounded in count and time.

    .venv/bin/python bench/bench_flood.py --seconds 20 --speedup 5 --repeat 3

--poll-cost runs the vehicle in this process instead and prints the CPU time its MAVLink polls
take per wall second in each phase (the thread's own CPU time: waiting for a CPU is not in it).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import socket
import statistics
import subprocess
import sys
import time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from autopilot.mavlink.udpguard import kernel_drops  # noqa: E402
from autopilot.sitl.processes import free_port, spawn_vehicle  # noqa: E402


def rss_kb(pid: int) -> int:
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def cpu_s(pid: int) -> float:
    """utime + stime of the process, in seconds."""
    with open(f"/proc/{pid}/stat") as fh:
        f = fh.read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def run_wait_s(pid: int) -> float:
    """Time the vehicle's main thread spent runnable but waiting for a CPU (schedstat), s."""
    try:
        with open(f"/proc/{pid}/schedstat") as fh:
            return int(fh.read().split()[1]) * 1e-9
    except (OSError, IndexError, ValueError):
        return 0.0


PHASES = ("quiet", "decoy", "junk", "valid")


def flooder(port: int, kind: str, seconds: float, max_datagrams: int, out, nice: int = 0) -> None:
    if nice:
        os.nice(nice)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    if kind in ("junk", "decoy"):
        payloads = [bytes([0x55]) + os.urandom(60) for _ in range(64)]
    else:
        enc = mavlink2.MAVLink(None, srcSystem=200, srcComponent=1)
        payloads = [mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(enc) for _ in range(64)]
    s.connect(("127.0.0.1", port))
    send = s.send
    n = 0
    end = time.monotonic() + seconds
    while n < max_datagrams and time.monotonic() < end:
        for p in payloads:
            try:
                send(p)
            except OSError:
                pass
        n += len(payloads)
    out.put(n)


def phase(
    label: str, gcs, pid: int, port: int, speedup: float, seconds: float, max_datagrams: int, nice: int = 0
) -> dict:
    q = mp.Queue()
    proc = decoy = None
    if label != "quiet":
        if label == "decoy":  # bound and never read: the kernel drops what its buffer cannot hold
            decoy = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            decoy.bind(("127.0.0.1", 0))
            port = decoy.getsockname()[1]
        proc = mp.Process(target=flooder, args=(port, label, seconds, max_datagrams, q, nice), daemon=True)
        proc.start()
    gcs_drops0 = kernel_drops(gcs.port) or 0
    rss0 = rss_kb(pid)
    cpu0 = cpu_s(pid)
    wait0 = run_wait_s(pid)
    t0 = time.monotonic()
    tb0 = None
    tb1 = None
    latencies, asked = [], 0
    pending: dict[int, float] = {}
    next_ask = t0
    drops, errors = [], None
    while time.monotonic() - t0 < seconds:
        now = time.monotonic()
        if now >= next_ask and now - t0 < seconds - 2.0:  # each one has its 2 s inside the phase
            gcs.mav.param_request_read_send(1, 1, b"", asked)  # by index: answers are matched
            pending[asked] = now
            asked += 1
            next_ask = now + 0.6
        m = gcs.recv_match(blocking=True, timeout=0.05)
        while m is not None:
            t = m.get_type()
            if t == "PARAM_VALUE" and m.param_index in pending:
                latencies.append(time.monotonic() - pending.pop(m.param_index))
            elif t in ("ATTITUDE", "SYSTEM_TIME") and m.get_srcSystem() == 1:
                if tb0 is None:
                    tb0 = (time.monotonic(), m.time_boot_ms)
                tb1 = (time.monotonic(), m.time_boot_ms)
            elif t == "SYS_STATUS" and m.get_srcSystem() == 1:
                drops.append(m.drop_rate_comm / 100)
                errors = m.errors_comm
            elif t == "HEARTBEAT" and m.get_srcSystem() == 1:
                gcs.mav.heartbeat_send(6, 8, 0, 0, 4)
            m = gcs.recv_match(blocking=False)
    rate = 0.0
    if proc is not None:
        proc.join(timeout=5)
        rate = q.get(timeout=5) / seconds if not q.empty() else 0.0
    if decoy is not None:
        decoy.close()
    wait = (run_wait_s(pid) - wait0) / max(time.monotonic() - t0, 1e-3)
    pacing = None
    cpu_per_sim = None
    if tb0 and tb1 and tb1[0] > tb0[0]:
        pacing = (tb1[1] - tb0[1]) / 1000.0 / (tb1[0] - tb0[0]) / speedup
        cpu_per_sim = (cpu_s(pid) - cpu0) / max((tb1[1] - tb0[1]) / 1000.0, 1e-3)
    within = sum(1 for x in latencies if x <= 2.0)
    late, lost = len(latencies) - within, len(pending)
    gcs_drops = (kernel_drops(gcs.port) or 0) - gcs_drops0
    rss_mb = (rss_kb(pid) - rss0) / 1024
    res = dict(
        label=label,
        rate=rate,
        pacing=pacing,
        cpu_per_sim=cpu_per_sim,
        wait=wait,
        asked=asked,
        answered=within,
        lat_med=statistics.median(latencies) if latencies else None,
        lat_max=max(latencies) if latencies else None,
        rss_mb=rss_mb,
        drop=statistics.median(drops) if drops else None,  # the flooder may stop a little early
        drop_max=max(drops) if drops else None,
        errors=errors,
    )
    pace = "n/a" if pacing is None else f"{pacing:.2f}"
    lat = "n/a" if not latencies else f"median {res['lat_med'] * 1000:.0f} ms, max {res['lat_max'] * 1000:.0f} ms"
    cpu = "n/a" if cpu_per_sim is None else f"{cpu_per_sim * 1000:.0f}"
    goals = [
        ("pacing", pacing is not None and abs(pacing - 1) <= 0.1),
        ("answers", asked > 0 and within == asked),
        ("rss", rss_mb < 10),
    ]
    if label in ("junk", "valid"):
        goals.append(("drops counted", bool(res["drop_max"]) and bool(res["errors"])))
    verdict = ", ".join(f"{name} {'ok' if good else 'MISSED'}" for name, good in goals)
    print(
        f"{label:>10}: {rate / 1000:7.1f} k datagrams/s | pacing {pace} of {speedup:g}x | "
        f"vehicle CPU {cpu} ms per sim s, waited for a CPU {wait * 1000:.0f} ms per wall s | "
        f"PARAM_REQUEST_READ {within}/{asked} within 2 s ({lat}; {late} late, {lost} lost; "
        f"{gcs_drops} datagrams dropped by the GCS's own socket) | "
        f"RSS {res['rss_mb']:+.1f} MB | "
        f"SYS_STATUS drop {res['drop']} % median, {res['drop_max']} % max, errors_comm {res['errors']} | "
        f"goals: {verdict} | "
        f"load {os.getloadavg()[0]:.1f}",
        flush=True,
    )
    return res


def _median(xs: list) -> float | None:
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def _ms(rs: list[dict], key: str) -> float | None:
    x = _median([r[key] for r in rs])
    return None if x is None else 1000 * x


def summary(rounds: list[dict], phases: list[str]) -> None:
    """Medians over the rounds, and the pacing of each flood relative to the decoy phase of the
    same round: the decoy costs the vehicle only the CPU the flooder process takes from this
    machine, so the ratio is what the vehicle's own receive path loses to the flood."""

    def fmt(x, f="{:.2f}"):
        return "n/a" if x is None else f.format(x)

    print(f"medians over {len(rounds)} round(s):")
    for p in phases:
        rs = [r[p] for r in rounds]
        pace = _median([x["pacing"] for x in rs])
        line = (
            f"{p:>10}: pacing {fmt(pace)} (runs {', '.join(fmt(x['pacing']) for x in rs)}) | "
            f"vehicle CPU {fmt(_ms(rs, 'cpu_per_sim'), '{:.0f}')} ms per sim s | "
            f"waited for a CPU {fmt(_ms(rs, 'wait'), '{:.0f}')} ms per wall s | "
            f"answered {sum(x['answered'] for x in rs)}/{sum(x['asked'] for x in rs)} within 2 s | "
            f"RSS max {max(x['rss_mb'] for x in rs):+.1f} MB"
        )
        if p in ("junk", "valid") and "decoy" in phases:
            rel = [
                r[p]["pacing"] / r["decoy"]["pacing"] if r[p]["pacing"] and r["decoy"]["pacing"] else None
                for r in rounds
            ]
            mrel = _median(rel)
            ok = mrel is not None and abs(mrel - 1) <= 0.1
            line += (
                f" | relative to decoy {fmt(mrel)} (runs {', '.join(fmt(x) for x in rel)}): "
                f"{'within' if ok else 'NOT within'} 10 %"
            )
        if pace is not None:
            line += f" | absolute: {'within' if abs(pace - 1) <= 0.1 else 'NOT within'} 10 % of the asked speedup"
        print(line, flush=True)


def poll_cost(speedup: float, seconds: float, max_datagrams: int, phases: list[str]) -> None:
    """--poll-cost: a quadcopter in this process on a real udpin socket, paced at `speedup`, a
    GCS socket asking for 10 Hz streams, and for each phase the CPU time (this thread's, so
    waiting for a CPU is not counted) the MAVLink server's polls take per wall second: what the
    vehicle's own receive, dispatch and send paths cost under the flood, apart from the machine."""
    from autopilot.mavlink.transport import Endpoint, UdpIn
    from autopilot.sitl.pacer import Pacer
    from autopilot.sitl.runner import attach_mavlink
    from autopilot.sitl.vehicles import vehicle_class

    v = vehicle_class("quadcopter")(seed=1)
    pacer = Pacer(speedup)
    udp = UdpIn(Endpoint("udpin", "127.0.0.1", 0))
    server = attach_mavlink(v, [udp], pacer)
    port = udp.sock.getsockname()[1]
    spent = [0.0, 0]
    poll = server.poll

    def timed(now_us: int, wall_s: float) -> None:
        t = time.thread_time()
        poll(now_us, wall_s)
        spent[0] += time.thread_time() - t
        spent[1] += 1

    server.poll = timed
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs.bind(("127.0.0.1", 0))
    gcs.setblocking(False)
    enc = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    beat = mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(enc)
    gcs.sendto(beat, ("127.0.0.1", port))
    gcs.sendto(mavlink2.MAVLink_request_data_stream_message(1, 1, 0, 10, 1).pack(enc), ("127.0.0.1", port))
    print(f"poll cost: quadcopter in this process, udpin:127.0.0.1:{port}, speedup {speedup:g}", flush=True)
    for label in ["warm-up"] + phases:
        proc = decoy = None
        if label not in ("quiet", "warm-up"):
            target = port
            if label == "decoy":
                decoy = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                decoy.bind(("127.0.0.1", 0))
                target = decoy.getsockname()[1]
            proc = mp.Process(target=flooder, args=(target, label, seconds, max_datagrams, mp.Queue()), daemon=True)
            proc.start()
        received, got, sim0 = server.links[0].stats.received, 0, v.sched.time_us
        spent[:] = [0.0, 0]
        pacer.reset(v.sched.time_us)
        t0 = next_beat = time.monotonic()
        while time.monotonic() - t0 < seconds:
            v.run_for(0.02)
            pacer.pace(v.sched.time_us)
            while True:
                try:
                    gcs.recv(65536)
                except BlockingIOError:
                    break
                got += 1
            if time.monotonic() >= next_beat:
                gcs.sendto(beat, ("127.0.0.1", port))
                next_beat += 1.0 / speedup  # 1 Hz of vehicle time
        wall = time.monotonic() - t0
        if proc is not None:
            proc.join(timeout=5)
        if decoy is not None:
            decoy.close()
        if label == "warm-up":
            continue
        print(
            f"{label:>10}: server polls {spent[0] / wall * 1000:5.1f} ms CPU per wall s "
            f"({spent[0] / max(spent[1], 1) * 1e6:4.0f} us per poll, {spent[1] / wall:.0f} polls/s) | "
            f"{(server.links[0].stats.received - received) / wall:6.0f} messages/s parsed | "
            f"{got / wall:4.0f} datagrams/s to the GCS | "
            f"pacing {(v.sched.time_us - sim0) * 1e-6 / wall / speedup:.2f} | "
            f"peers {len(udp._peers)}, throttled {len(udp.guard.throttled)}",
            flush=True,
        )
    udp.close()
    gcs.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="length of each phase (wall s)")
    ap.add_argument("--speedup", type=float, default=5.0)
    ap.add_argument("--max-datagrams", type=int, default=10_000_000, help="bound per flood")
    ap.add_argument("--phases", default=",".join(PHASES), help=f"comma-separated, of {', '.join(PHASES)}")
    ap.add_argument(
        "--flooder-nice",
        type=int,
        default=0,
        help="nice increment of the flooder (e.g. 19: it gets the CPU the vehicle leaves, less contention)",
    )
    ap.add_argument(
        "--poll-cost",
        action="store_true",
        help="instead: the vehicle in this process, the CPU its MAVLink polls take per phase",
    )
    ap.add_argument("--repeat", type=int, default=1, help="rounds of all the phases, in turn (medians are printed)")
    a = ap.parse_args()
    phases = [p.strip() for p in a.phases.split(",") if p.strip()]
    if not phases or any(p not in PHASES for p in phases):
        ap.error(f"--phases takes a comma-separated list of {', '.join(PHASES)}")
    if not 1 <= a.seconds <= 120:
        ap.error("--seconds must be 1..120")
    if not 1 <= a.repeat <= 10:
        ap.error("--repeat must be 1..10")
    if a.poll_cost:
        for _ in range(a.repeat):
            poll_cost(a.speedup, a.seconds, a.max_datagrams, phases)
        return 0
    port = free_port()
    total = a.repeat * len(phases) * a.seconds + 60
    veh = spawn_vehicle(
        f"udpin:127.0.0.1:{port}", speedup=a.speedup, duration_s=total * a.speedup, cwd=ROOT, stdout=subprocess.DEVNULL
    )
    gcs = mavutil.mavlink_connection(
        f"udpout:127.0.0.1:{port}", source_system=255, source_component=190, dialect="ardupilotmega"
    )
    # this process is starved too on a busy machine: ~0.3 s of 10 Hz streams at 5x fill the default
    # buffer, and an answer lost there is not the vehicle's fault (the GCS's own drops are printed)
    gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            gcs.mav.heartbeat_send(6, 8, 0, 0, 4)
            if gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5) is not None:
                break
        else:
            print("no vehicle", file=sys.stderr)
            return 1
        gcs.mav.request_data_stream_send(1, 1, 0, 10, 1)
        print(
            f"vehicle pid {veh.pid}, udpin:127.0.0.1:{port}, speedup {a.speedup:g}, "
            f"{a.seconds:g} s per phase, {os.cpu_count()} CPUs (load {os.getloadavg()[0]:.1f})"
        )
        # warm-up: lazy start-up work (imports, first designs) is not growth. Until the RSS has
        # held within 1 MB for 3 s (at least 5 s, at most 40 s)
        t_start, held = time.monotonic(), []
        while time.monotonic() - t_start < 40:
            if gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5) is not None:
                gcs.mav.heartbeat_send(6, 8, 0, 0, 4)
            held = [(t, r) for t, r in held if time.monotonic() - t <= 3] + [(time.monotonic(), rss_kb(veh.pid))]
            steady = time.monotonic() - held[0][0] >= 2.9 and max(r for _, r in held) - held[0][1] < 1024
            if steady and time.monotonic() - t_start >= 5:
                break
        rounds = []
        for r in range(a.repeat):
            if a.repeat > 1:
                print(f"round {r + 1} of {a.repeat}", flush=True)
            rounds.append(
                {p: phase(p, gcs, veh.pid, port, a.speedup, a.seconds, a.max_datagrams, a.flooder_nice) for p in phases}
            )
        summary(rounds, phases)
    finally:
        gcs.close()
        veh.terminate()
        try:
            veh.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            veh.kill()
    return 0


if __name__ == "__main__":
    sys.exit(main())
