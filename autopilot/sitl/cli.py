"""`python -m autopilot run ...`: start a vehicle that serves MAVLink."""

from __future__ import annotations

import argparse
import math
import signal
import sys

from autopilot.mavlink.endpoints import open_transport
from autopilot.mavlink.transport import TransportError
from autopilot.params import ParamError
from autopilot.sitl import locations
from autopilot.sitl.vehicles import PLANTS


def _speedup(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"--speedup wants a finite number >= 0 (0 as fast as possible), got {text!r}")
    return v


def _nonneg_int(what: str, hi: int):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            v = -1
        if not 0 <= v <= hi:
            raise argparse.ArgumentTypeError(f"{what} wants an integer 0..{hi}, got {text!r}")
        return v

    return parse


def _duration(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"--duration wants simulated seconds > 0, got {text!r}")
    return v


def _sysid(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if not 1 <= v <= 255:
        raise argparse.ArgumentTypeError(f"--sysid wants an integer 1..255, got {text!r}")
    return v


def _home(text: str) -> tuple[float, float, float, float]:
    """LAT,LON,ALT_M[,HDG_DEG] or a name from the locations files (sitl/locations.py)."""
    named = locations.lookup(text)
    if named is not None:
        return named
    parts = text.split(",")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--home wants LAT,LON,ALT_M,HDG_DEG numbers or a location name ({locations.names_hint()}), got {text!r}"
        ) from None
    if len(vals) == 3:
        vals.append(0.0)
    if len(vals) != 4:
        raise argparse.ArgumentTypeError("--home wants LAT,LON,ALT_M,HDG_DEG")
    lat, lon, alt, hdg = vals
    if not all(math.isfinite(v) for v in vals) or not (
        -90 <= lat <= 90 and -180 <= lon <= 180 and -500 <= alt <= 9000 and 0 <= hdg <= 360
    ):
        raise argparse.ArgumentTypeError(
            f"--home {text!r} out of range (lat +-90, lon +-180, alt -500..9000 m, heading 0..360)"
        )
    return lat, lon, alt, hdg


class _OneLineParser(argparse.ArgumentParser):
    """A bad value is one line on stderr (what is wrong, what is allowed) and exit 2."""

    def error(self, message: str):
        self.exit(2, f"error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    ap = _OneLineParser(prog="python -m autopilot", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_OneLineParser)
    r = sub.add_parser("run", help="run a vehicle serving MAVLink")
    r.add_argument(
        "--plant",
        choices=tuple(PLANTS),
        default="quadcopter",
        help="; ".join(f"{k}: {e.summary}" for k, e in PLANTS.items()),
    )
    r.add_argument(
        "--mavlink",
        action="append",
        metavar="URL",
        help="MAVLink endpoint, pymavlink notation (repeatable); default udpout:127.0.0.1:14550",
    )
    r.add_argument("--speedup", type=_speedup, default=1.0, help="1 real time, >1 faster, 0 as fast as possible")
    r.add_argument(
        "--home",
        type=_home,
        default=(-35.363262, 149.165237, 584.0, 0.0),
        help="LAT,LON,ALT_M,HDG_DEG (default ArduPilot's CMAC test field)",
    )
    r.add_argument("--sysid", type=_sysid, default=None, help="MAVLink system id (SYSID_THISMAV)")
    r.add_argument(
        "--controller",
        choices=("pid", "lqr"),
        default=None,
        help="control law at start (CTRL_TYPE 0 or 1; switchable in flight by PARAM_SET)",
    )
    r.add_argument(
        "--seed",
        type=_nonneg_int("--seed", 2**32 - 1),
        default=0,
        help="seed for every sensor and wind RNG (0..2^32-1)",
    )
    r.add_argument("--params", metavar="FILE", help="NAME VALUE lines applied at start")
    r.add_argument(
        "--param-save", metavar="FILE", help="load this file if it exists and save every PARAM_SET to it (atomic)"
    )
    r.add_argument("--instance", type=_nonneg_int("--instance", 99), default=0, help="adds 10*N to default ports")
    r.add_argument("--duration", type=_duration, default=None, metavar="S", help="stop after S simulated seconds")
    r.add_argument("--log", metavar="FILE", help="CSV flight log: truth, estimate and estimation error at 10 Hz")
    r.add_argument(
        "--can",
        metavar="SPEC",
        help="mirror motor commands as DroneCAN on a python-can bus: virtual:NAME (in-process), "
        "slcan-pty:[LINK] (a pseudo-terminal for other processes), socketcan:IFACE",
    )
    r.add_argument(
        "--tlog", metavar="FILE", help="record every MAVLink packet sent and received (tlog, simulated-time stamps)"
    )
    r.add_argument(
        "--signing-key",
        metavar="FILE",
        help="MAVLink 2 signing key: a 32-byte file, or one line of text (a passphrase, hashed "
        "with SHA-256 as MAVProxy's `signing setup`). Unsigned frames are then ignored",
    )
    r.add_argument(
        "--signing-trust",
        metavar="URL",
        action="append",
        default=[],
        help="a --mavlink endpoint (as written) whose unsigned frames are accepted (repeatable; default none)",
    )
    c = sub.add_parser("compare", help="re-run a vehicle's seed study: metrics table and PNGs")
    c.add_argument("--plant", choices=tuple(PLANTS), default="quadcopter")
    c.add_argument(
        "--scenario",
        default=None,
        help="a scenario of the plant's study or all; an unknown name lists them. quadcopter: "
        "step-xyz (0.4 m in x, y and z at once), attitude (0.1 rad roll), altitude-ramp; "
        "the other plants' are in docs/<plant>.md. Default: the study's own",
    )
    c.add_argument("--seed", type=int, default=3)
    c.add_argument(
        "--png", metavar="PREFIX", default="compare", help="write PREFIX-SCENARIO.png (default compare-SCENARIO.png)"
    )
    from autopilot.campaign.cli import add_parser as add_campaign

    add_campaign(sub)
    return ap


def _compare(args) -> int:
    from autopilot.sitl.vehicles import study_module

    study = study_module(args.plant)
    return study.run(args.scenario or study.DEFAULT_SCENARIO, args.seed, args.png)


def _open_sinks(args, vehicle, server, runner) -> None:
    """The optional recorders: --tlog (MAVLink packets) and --log (truth and estimate CSV)."""
    if args.tlog:
        from autopilot.sitl.tlog_recorder import TlogRecorder

        rec = TlogRecorder(server, args.tlog)
        runner.closers.append(rec.close)
    if args.log:
        from autopilot.sitl.flightlog import FlightLog

        log = FlightLog(vehicle, args.log)
        vehicle.add_task("flightlog", FlightLog.RATE_HZ, log)
        runner.closers.append(log.close)


def _join_values(argv: list[str]) -> list[str]:
    """`--home -35.36,...` looks like an option to argparse; glue such values to their option
    (`--home=-35.36,...`), as ArduPilot's `-L` and sim_vehicle users type them."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if (
            a in ("--home", "--speedup", "--seed", "--instance", "--duration", "--sysid")
            and i + 1 < len(argv)
            and argv[i + 1].startswith("-")
            and not argv[i + 1].startswith("--")
        ):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(_join_values(argv))
    if args.cmd == "compare":
        return _compare(args)
    if args.cmd == "campaign":
        from autopilot.campaign.cli import main as campaign_main

        return campaign_main(args)
    # handle SIGINT/SIGTERM from the first moment, so a stop during start-up is clean too
    import threading

    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    import os

    from autopilot.sitl.pacer import Pacer
    from autopilot.sitl.runner import Runner, RunOptions, attach_mavlink
    from autopilot.sitl.vehicles import vehicle_class

    extra = {}
    if args.sysid is not None:
        extra["SYSID_THISMAV"] = args.sysid
    if args.controller is not None:
        extra["CTRL_TYPE"] = 1 if args.controller == "lqr" else 0
    from autopilot.mavlink.signing import SigningKeyError, SigningPolicy, load_key_file
    from autopilot.params import clean_stale_temp_files

    try:
        vehicle = vehicle_class(args.plant)(home=args.home, seed=args.seed, params_file=args.params)
        if args.param_save:
            clean_stale_temp_files(args.param_save)
            if os.path.exists(args.param_save):
                vehicle.params.load_file(args.param_save)
            vehicle.params.save_path = args.param_save
        for name, value in extra.items():  # the command line has the last word
            vehicle.params.set(name, value, save=False)
        key = load_key_file(args.signing_key) if args.signing_key else None
        signing = SigningPolicy(key, args.param_save + ".signing" if args.param_save else None)
    except (ParamError, OSError, SigningKeyError) as exc:  # SigningError is one
        print(f"error: {exc}", file=sys.stderr)
        return 2

    # --instance shifts the default endpoint only; explicit URLs are taken as written
    urls = args.mavlink or ["udpout:127.0.0.1:14550"]
    offset = 0 if args.mavlink else args.instance
    unknown = [u for u in args.signing_trust if u not in urls]
    if unknown:
        print(
            f"error: --signing-trust {unknown[0]!r} is not one of the --mavlink endpoints ({', '.join(urls)})",
            file=sys.stderr,
        )
        return 2
    transports = []
    try:
        for url in urls:
            transports.append(open_transport(url, offset))
    except TransportError as exc:
        for t in transports:
            t.close()
        print(f"error: {exc}", file=sys.stderr)
        return 2
    mirror = None
    if args.can and not hasattr(vehicle, "attach_can"):
        for t in transports:
            t.close()
        print(f"error: --can: the {args.plant} vehicle has no CAN mirror", file=sys.stderr)
        return 2
    if args.can:
        from autopilot.can_mirror.buses import CanBusError, open_bus

        try:
            bus = open_bus(args.can)
        except CanBusError as exc:
            for t in transports:
                t.close()
            print(f"error: {exc}", file=sys.stderr)
            return 2
        mirror = vehicle.attach_can(bus)
        where = getattr(bus, "device_path", None)
        print(
            f"CAN: DroneCAN node {mirror.node_id} on {args.can}"
            + (f" ({where})" if where else "")
            + f", actuator commands {mirror.esc_rate_hz:g} Hz, bus load {100 * mirror.bus_load():.1f} %",
            file=sys.stderr,
            flush=True,
        )
    pacer = Pacer(args.speedup)
    trusted = tuple(i for i, u in enumerate(urls) if u in args.signing_trust)
    server = attach_mavlink(vehicle, transports, pacer, mirror, signing=signing, trusted=trusted)
    runner = Runner(vehicle, server, pacer, RunOptions(args.speedup, args.duration, warm_up=True), stop_event=stop)
    if signing.store_path:
        runner.closers.append(signing.save)  # the last timestamps, so a restart cannot be replayed into
    if mirror is not None:
        runner.closers.append(mirror.close)
    try:
        _open_sinks(args, vehicle, server, runner)
    except OSError as exc:
        for close in runner.closers:
            close()
        server.close()
        if mirror is not None:
            mirror.close()
        print(f"error: cannot write {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 2
    print(
        f"{args.plant}: sysid {server.sysid}, MAVLink on {', '.join(str(t.endpoint) for t in transports)}, "
        f"speedup {args.speedup:g}",
        file=sys.stderr,
        flush=True,
    )
    runner.run()
    print(f"stopped at t={vehicle.time_s:.1f} s sim, pacer overruns {pacer.overruns}", file=sys.stderr)
    return 0
