"""Command line: ``python -m gcs_tools [common options] SUBCOMMAND ...``.

Exit codes: 0 ok, 1 failure (mission/param refused, bad file, flight error),
2 usage, 3 no vehicle / link lost, 4 overall --timeout, 5 final COMMAND_ACK
refusal, 130 interrupted.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence

from formats.numbers import format_param_value
from gcs_tools import __version__
from gcs_tools.connect import (
    DEFAULT_LINK_TIMEOUT_S,
    DEFAULT_SOURCE_COMPONENT,
    DEFAULT_SOURCE_SYSTEM,
    DEFAULT_TARGET_COMPONENT,
    DEFAULT_TARGET_SYSTEM,
    DEFAULT_URL,
    VehicleLink,
)
from gcs_tools.errors import (
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    FormatError,
    GcsError,
    ParamFileError,
    ParamRefusedError,
    WaypointFileError,
)
from gcs_tools.signing import optional_key, use_key

PROG = "python -m gcs_tools"

COMMON_DEFAULTS = {
    "connect": DEFAULT_URL,
    "source_system": DEFAULT_SOURCE_SYSTEM,
    "source_component": DEFAULT_SOURCE_COMPONENT,
    "target_system": DEFAULT_TARGET_SYSTEM,
    "target_component": DEFAULT_TARGET_COMPONENT,
    "timeout": None,
    "link_timeout": DEFAULT_LINK_TIMEOUT_S,
    "signing_key": None,
}

# Wall-second --timeout per command when none is given (None: no limit).
DEFAULT_TIMEOUTS = {
    "mission upload": 30.0,
    "mission download": 30.0,
    "mission clear": 15.0,
    "fly-mission": 600.0,
    "altitude-ramp": None,  # computed from --to/--rate/--hold
    "params get": 15.0,
    "params set": 15.0,
    "params dump": 120.0,
    "params load": 300.0,
    "monitor": None,  # forever; with --count N: N + 15 s
    "record": None,  # until --duration or SIGINT/SIGTERM
    "summary": None,
    "compare": None,
    "replay": None,
    "can-monitor": None,  # --count N lines or --duration S
}


# -- output ------------------------------------------------------------------------


def out(text: str) -> None:
    """CLI standard output (flushed so progress shows live)."""
    print(text, flush=True)


def err(text: str) -> None:
    """CLI error output."""
    print(f"gcs_tools: error: {text}", file=sys.stderr, flush=True)


# -- argument types ----------------------------------------------------------------


def _number(kind: Callable[[str], float], check: Callable[[float], bool], what: str):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
        if isinstance(value, float) and not math.isfinite(value) or not check(value):
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
        return value

    parse.__name__ = what
    return parse


positive_float = _number(float, lambda v: v > 0, "a positive number")
nonneg_float = _number(float, lambda v: v >= 0, "a non-negative number")
finite_float = _number(float, lambda v: True, "a number")
system_id = _number(int, lambda v: 1 <= v <= 255, "a system id (1..255)")
component_id = _number(int, lambda v: 0 <= v <= 255, "a component id (0..255)")
positive_int = _number(int, lambda v: v >= 1, "a positive integer")


ID_NAMES = ("source_system", "source_component", "target_system", "target_component")


def _duration_option(parser, until: str) -> None:
    """--duration S: stop after S wall seconds (None: until `until`)."""
    parser.add_argument(
        "--duration",
        metavar="S",
        type=positive_float,
        default=None,
        help=f"stop after S wall seconds (default: until {until})",
    )


def _ids(args: argparse.Namespace) -> dict:
    """The four MAVLink ids the command line gave (or their defaults), as keyword arguments."""
    return {name: getattr(args, name) for name in ID_NAMES}


def _id_options(parser, targets: bool = True, context: str = "") -> None:
    """--source-system and --source-component (and --target-system, --target-component), each
    SUPPRESSed so that a value given before the subcommand is not overwritten."""
    options = [
        ("--source-system", system_id, "our MAVLink system id", DEFAULT_SOURCE_SYSTEM),
        ("--source-component", component_id, "our MAVLink component id", DEFAULT_SOURCE_COMPONENT),
        ("--target-system", system_id, "vehicle system id", DEFAULT_TARGET_SYSTEM),
        ("--target-component", component_id, "vehicle component id", DEFAULT_TARGET_COMPONENT),
    ]
    for flag, kind, what, default in options if targets else options[:2]:
        parser.add_argument(
            flag, metavar="N", type=kind, default=argparse.SUPPRESS, help=f"{what}{context} (default {default})"
        )


def _common_options(parser: argparse.ArgumentParser) -> None:
    # SUPPRESS keeps values given before the subcommand from being overwritten.
    group = parser.add_argument_group("connection")
    s = argparse.SUPPRESS
    group.add_argument(
        "--connect", metavar="URL", default=s, help=f"pymavlink connection string (default {DEFAULT_URL})"
    )
    _id_options(group)
    group.add_argument(
        "--timeout",
        metavar="S",
        type=positive_float,
        default=s,
        help="overall limit in wall seconds (default depends on the command)",
    )
    _signing_key_option(group)
    group.add_argument(
        "--link-timeout",
        metavar="S",
        type=positive_float,
        default=s,
        help=f"link lost after this many wall seconds without a vehicle HEARTBEAT (default {DEFAULT_LINK_TIMEOUT_S:g})",
    )


SIGNING_KEY_HELP = (
    "sign every frame with this MAVLink 2 key and accept only frames signed with it "
    "(32-byte file, or one line of text: a passphrase, as MAVProxy's signing setup)"
)
# subcommands that read files and send no MAVLink: a --signing-key given to them is refused
NO_LINK = ("summary", "compare")


def _signing_key_option(parser) -> None:
    parser.add_argument("--signing-key", metavar="FILE", default=argparse.SUPPRESS, help=SIGNING_KEY_HELP)


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser for every subcommand."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Ground-station tools for an ArduPilot (ArduCopter) vehicle over MAVLink 2.",
    )
    parser.add_argument("--version", action="version", version=f"gcs_tools {__version__}")
    _common_options(parser)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def leaf(sub, name: str, key: str, help_text: str, func=None, file: bool = False) -> argparse.ArgumentParser:
        """A subcommand with the common options (and a FILE argument, and its function)."""
        p = sub.add_parser(name, help=help_text, description=help_text)
        _common_options(p)
        p.set_defaults(key=key)
        if file:
            p.add_argument("file", metavar="FILE")
        if func is not None:
            p.set_defaults(func=func)
        return p

    mission = commands.add_parser("mission", help="upload, download or clear the mission")
    mission_sub = mission.add_subparsers(dest="action", metavar="ACTION", required=True)
    upload = "upload a QGC WPL 110 file, or a QGroundControl .plan (mission, geofence and rally points)"
    leaf(mission_sub, "upload", "mission upload", upload, cmd_mission_upload, file=True)
    download = (
        "download the vehicle's mission into a QGC WPL 110 file, or mission, geofence and rally points into FILE.plan"
    )
    leaf(mission_sub, "download", "mission download", download, cmd_mission_download, file=True)
    p = leaf(mission_sub, "clear", "mission clear", "clear the vehicle's mission")
    p.add_argument("--all", action="store_true", help="also clear the geofence and the rally points")
    p.set_defaults(func=cmd_mission_clear)

    p = leaf(
        commands,
        "fly-mission",
        "fly-mission",
        "upload FILE (QGC WPL, or a .plan with its fence and rally points), arm in GUIDED, take off, "
        "fly it in AUTO until landed and disarmed",
    )
    p.add_argument("file", metavar="FILE")
    p.add_argument(
        "--takeoff-alt",
        metavar="M",
        type=positive_float,
        default=None,
        help="takeoff altitude (default: first NAV_TAKEOFF in FILE, else 10)",
    )
    p.add_argument("--track-csv", metavar="PATH", default=None, help="write every GLOBAL_POSITION_INT as a CSV row")
    p.set_defaults(func=cmd_fly_mission)

    p = leaf(
        commands,
        "altitude-ramp",
        "altitude-ramp",
        "climb or descend at a fixed rate in GUIDED (taking off first if needed)",
    )
    p.add_argument("--to", metavar="M", type=finite_float, required=True, help="final altitude above home")
    p.add_argument("--rate", metavar="MPS", type=positive_float, required=True, help="vertical speed of the target")
    p.add_argument(
        "--hold",
        metavar="S",
        type=nonneg_float,
        default=2.0,
        help="vehicle seconds within 0.5 m of --to before success (default 2)",
    )
    p.add_argument(
        "--frame",
        choices=("global", "local"),
        default="global",
        help="SET_POSITION_TARGET_GLOBAL_INT (default) or _LOCAL_NED",
    )
    p.add_argument("--track-csv", metavar="PATH", default=None, help="write every GLOBAL_POSITION_INT as a CSV row")
    p.set_defaults(func=cmd_altitude_ramp)

    params = commands.add_parser("params", help="read and write parameters")
    params_sub = params.add_subparsers(dest="action", metavar="ACTION", required=True)
    p = leaf(params_sub, "get", "params get", "print parameter values")
    p.add_argument("names", metavar="NAME", nargs="+")
    p.set_defaults(func=cmd_params_get)
    p = leaf(params_sub, "set", "params set", "set a parameter and check the vehicle's echo")
    p.add_argument("name", metavar="NAME")
    p.add_argument("value", metavar="VALUE", type=finite_float)
    p.set_defaults(func=cmd_params_set)
    p = leaf(params_sub, "dump", "params dump", "save all parameters as NAME VALUE lines")
    p.add_argument("file", metavar="FILE", help="output file, '-' for stdout")
    p.set_defaults(func=cmd_params_dump)
    p = leaf(params_sub, "load", "params load", "set every parameter of a NAME VALUE file")
    p.add_argument("file", metavar="FILE")
    p.set_defaults(func=cmd_params_load)

    p = leaf(
        commands,
        "monitor",
        "monitor",
        "print a status line every second and STATUSTEXTs as they arrive "
        "(without --count, --timeout S watches for S seconds and exits 0)",
    )
    p.add_argument("--count", metavar="N", type=positive_int, default=None, help="stop after N status lines")
    p.set_defaults(func=cmd_monitor)
    _tlog_commands(commands)
    _can_monitor_command(commands)
    return parser


def _can_monitor_command(commands) -> None:
    """can-monitor (the vehicle's DroneCAN actuator mirror)."""
    p = commands.add_parser(
        "can-monitor",
        help="decode the vehicle's DroneCAN actuator mirror",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Decode the DroneCAN transfers on --bus and print one line per second of bus time:\n"
            "per data type and node its rate and latest values (ESC RawCommand raw 0..8191 and\n"
            "thrust fraction, ArrayCommand actuator commands, NodeStatus). --bus is\n"
            "  virtual:NAME     python-can virtual channel (same process only)\n"
            "  slcan:DEVICE     SLCAN device, e.g. the pty of the vehicle's slcan-pty: bus\n"
            "  socketcan:IFACE  Linux SocketCAN interface\n"
            "  mavcan:URL       CAN over MAVLink (MAV_CMD_CAN_FORWARD, CAN_FRAME) from\n"
            "                   --target-system/--target-component (default 1/1)\n"
            "--csv FILE writes time_s,type,node,transfer_id,channel,raw,value rows ('-':\n"
            "standard output, no lines). Exit 0 at the end, 2 for a bad --bus, 3 if the bus\n"
            "cannot be opened."
        ),
    )
    p.set_defaults(key="can-monitor")
    p.add_argument("--bus", metavar="SPEC", required=True, help="the CAN bus (see above)")
    p.add_argument("--csv", metavar="FILE", default=None, help="also write every channel value as a CSV row")
    _signing_key_option(p)  # mavcan: only
    stop = p.add_mutually_exclusive_group()
    stop.add_argument("--count", metavar="N", type=positive_int, default=None, help="stop after N lines")
    _duration_option(stop, "interrupted")
    p.add_argument(
        "--mavcan-bus",
        metavar="N",
        type=_number(int, lambda v: 1 <= v <= 255, "a bus number 1..255"),
        default=1,
        help="vehicle CAN bus for mavcan: (1-based, default 1)",
    )
    _id_options(p, context=" for mavcan:")
    p.set_defaults(func=cmd_can_monitor)


def _tlog_commands(commands) -> None:
    """record, summary, compare and replay (telemetry logs)."""
    from gcs_tools.tlogcompare import ALIGNMENTS, DEFAULT_TOLERANCES

    def offline(name: str, help_text: str, description: str) -> argparse.ArgumentParser:
        p = commands.add_parser(
            name, help=help_text, description=description, formatter_class=argparse.RawDescriptionHelpFormatter
        )
        p.set_defaults(key=name)
        return p

    p = offline(
        "record",
        "record the link to a tlog as a GCS (like MAVProxy)",
        "Connect as a GCS, send a HEARTBEAT every second, ask each vehicle for all its\n"
        "streams (REQUEST_DATA_STREAM MAV_DATA_STREAM_ALL) and write every message\n"
        "received, and every one sent, to FILE with wall-clock timestamps. The file is\n"
        "flushed every second; SIGINT/SIGTERM stop the recording cleanly (exit 0).",
    )
    p.add_argument("file", metavar="FILE", help="tlog to write (overwritten)")
    s = argparse.SUPPRESS
    p.add_argument("--connect", metavar="URL", default=s, help=f"pymavlink connection string (default {DEFAULT_URL})")
    _duration_option(p, "SIGINT/SIGTERM")
    p.add_argument(
        "--rate",
        metavar="HZ",
        type=_number(int, lambda v: 1 <= v <= 65535, "an integer 1..65535"),
        default=4,
        help="stream rate requested from the vehicle (default 4)",
    )
    _id_options(p, targets=False)
    _signing_key_option(p)
    p.set_defaults(func=cmd_record)

    p = offline(
        "summary",
        "print what a recorded flight did",
        "Duration, vehicle, modes flown and time in each, arming, mission items\n"
        "reached, max relative altitude and ground speed, distance flown, STATUSTEXTs\n"
        "and message counts/rates per type (top 15). Exit 1 if FILE is unreadable.",
    )
    p.add_argument("file", metavar="FILE", help="tlog to read")
    p.set_defaults(func=cmd_summary)

    defaults = "\n".join(f"  {name} {tol:g}" for name, tol in DEFAULT_TOLERANCES.items())
    p = offline(
        "compare",
        "compare a flight with a reference flight, field by field",
        "Align RUN and REFERENCE, interpolate RUN's vehicle telemetry at REFERENCE's\n"
        "sample times and report each field's max and RMS deviation and the first time\n"
        "it left its tolerance. Exit 0 if every field is within tolerance, 1 if any\n"
        "is not, 2 on usage or file errors.\n\n"
        "Fields are MESSAGE.field names (GLOBAL_POSITION_INT.lat/.lon as metres\n"
        "north/east, relative_alt in m, angles wrap-aware) or mission_events (the\n"
        "MISSION_ITEM_REACHED seqs, which must match exactly). Defaults (tolerance):\n"
        f"{defaults}\n\n"
        "--config FILE: one 'FIELD TOLERANCE' per line ('#' starts a comment), e.g.\n"
        "  GLOBAL_POSITION_INT.relative_alt 0.5\n"
        "  VFR_HUD.climb 0.3\n"
        "Without --fields, fields named in --config/--tol are compared too; with\n"
        "--fields, only those (--config entries for others are ignored). --tol wins\n"
        "over --config, which wins over the defaults. --fields and --tol take several\n"
        "values: put RUN.tlog REFERENCE.tlog first (or end the list with --).",
    )
    p.add_argument("run", metavar="RUN.tlog", help="the flight to check")
    p.add_argument("reference", metavar="REFERENCE.tlog", help="the expected flight")
    p.add_argument(
        "--align",
        choices=ALIGNMENTS,
        default="time",
        help="t=0 at the first vehicle message (time, default), the first arming "
        "(arm), the first MISSION_ITEM_REACHED (first-reached), or that and again at every "
        "later one (each-reached: each leg from its own start)",
    )
    p.add_argument(
        "--from",
        dest="start_s",
        metavar="S",
        type=float,
        default=None,
        help="compare series only from aligned time S on (e.g. 0: from the alignment event)",
    )
    p.add_argument(
        "--until",
        dest="end_s",
        metavar="S",
        type=float,
        default=None,
        help="compare series only up to aligned time S (mission events are always compared whole)",
    )
    p.add_argument(
        "--time-tol",
        dest="time_tol_s",
        metavar="S",
        type=float,
        default=0.0,
        help="let the run lead or lag the reference by up to S seconds (a tube; default 0)",
    )
    p.add_argument("--fields", metavar="F", nargs="+", default=None, help="fields to compare (default: the list above)")
    p.add_argument(
        "--tol",
        metavar="FIELD=VALUE",
        nargs="+",
        action="extend",
        default=[],
        help="absolute tolerance of FIELD (repeatable)",
    )
    p.add_argument("--config", metavar="FILE", default=None, help="tolerance file of 'FIELD TOLERANCE' lines")
    p.add_argument(
        "--plot", metavar="PNG", default=None, help="write an overlay of run and reference, one subplot per field"
    )
    p.set_defaults(func=cmd_compare)

    p = offline(
        "replay",
        "play a recorded flight's vehicle packets to a GCS",
        "Send the vehicle's packets of FILE (raw, as recorded; not the GCS's) to\n"
        "--mavlink at the recorded pace scaled by --speed, so QGroundControl or MAVProxy\n"
        "can watch the flight. Exit 0 at the end (or on SIGINT/SIGTERM).",
    )
    p.add_argument("file", metavar="FILE", help="tlog to play")
    p.add_argument(
        "--mavlink",
        metavar="URL",
        default="udpout:127.0.0.1:14550",
        help="pymavlink connection string to send to (default udpout:127.0.0.1:14550)",
    )
    p.add_argument(
        "--speed",
        metavar="X",
        type=nonneg_float,
        default=1.0,
        help="pace factor: 2 = twice as fast, 0 = as fast as possible (default 1)",
    )
    p.add_argument("--loop", action="store_true", help="start over at the end until interrupted")
    _signing_key_option(p)  # each packet packed again and signed as it is sent
    p.set_defaults(func=cmd_replay)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse ``argv`` and fill common defaults, including the per-command timeout."""
    args = build_parser().parse_args(argv)
    for name, value in COMMON_DEFAULTS.items():
        if not hasattr(args, name):
            setattr(args, name, value)
    if args.timeout is None:
        args.timeout = default_timeout(args)
    return args


def default_timeout(args: argparse.Namespace) -> float | None:
    key = args.key
    if key == "altitude-ramp":
        return 60.0 + 3.0 * (abs(args.to) / args.rate + args.hold)
    if key == "monitor":
        return None if args.count is None else args.count + 15.0
    return DEFAULT_TIMEOUTS[key]


# -- commands ----------------------------------------------------------------------


def connect(args: argparse.Namespace) -> VehicleLink:
    """Open --connect, arm the --timeout deadline and wait for the vehicle HEARTBEAT."""
    key = optional_key(args.signing_key)
    link = VehicleLink(args.connect, link_timeout=args.link_timeout, **_ids(args))
    use_key(link.master, key)
    try:
        link.set_deadline(args.timeout, what=args.key)
        link.wait_vehicle(timeout=link.remaining() if args.timeout else 1e9)
    except BaseException:
        link.close()
        raise
    return link


def cmd_mission_upload(args: argparse.Namespace) -> int:
    from formats.plan import is_plan_file, load_plan
    from formats.wpl import load_wpl
    from gcs_tools.mission import upload_mission, upload_plan

    if is_plan_file(args.file):
        plan = load_plan(args.file)
        with connect(args) as link:
            upload_plan(link, plan, timeout=link.remaining() or 30.0)
        out(
            f"uploaded {len(plan.mission)} mission items, {len(plan.fence)} fence items and "
            f"{len(plan.rally)} rally points from {args.file}"
        )
        return EXIT_OK
    items = load_wpl(args.file)
    with connect(args) as link:
        upload_mission(link, items, timeout=link.remaining() or 30.0)
    out(f"uploaded {len(items)} items from {args.file}")
    return EXIT_OK


def cmd_mission_download(args: argparse.Namespace) -> int:
    from formats.plan import save_plan
    from formats.wpl import save_wpl
    from gcs_tools.mission import download_mission, download_plan

    if str(args.file).lower().endswith(".plan"):
        with connect(args) as link:
            plan = download_plan(link, timeout=link.remaining() or 30.0)
        save_plan(args.file, plan)
        out(
            f"downloaded {len(plan.mission)} mission items, {len(plan.fence)} fence items and "
            f"{len(plan.rally)} rally points to {args.file}"
        )
        return EXIT_OK
    with connect(args) as link:
        items = download_mission(link, timeout=link.remaining() or 30.0)
    save_wpl(args.file, items)
    out(f"downloaded {len(items)} items to {args.file}")
    return EXIT_OK


def cmd_mission_clear(args: argparse.Namespace) -> int:
    from gcs_tools.mission import FENCE_TYPE, MISSION_TYPE, RALLY_TYPE, clear_mission

    with connect(args) as link:
        for mtype in (MISSION_TYPE, FENCE_TYPE, RALLY_TYPE) if args.all else (MISSION_TYPE,):
            clear_mission(link, mission_type=mtype)
    out("mission, fence and rally points cleared" if args.all else "mission cleared")
    return EXIT_OK


def cmd_fly_mission(args: argparse.Namespace) -> int:
    from formats.plan import is_plan_file, load_plan
    from formats.wpl import load_wpl
    from gcs_tools.fly import fly_mission
    from gcs_tools.mission import FENCE_TYPE, RALLY_TYPE, upload_mission

    plan = load_plan(args.file) if is_plan_file(args.file) else None
    items = plan.mission if plan else load_wpl(args.file)
    with connect(args) as link:
        if plan is not None:  # the plan's fence and rally points go up first
            upload_mission(link, plan.fence, mission_type=FENCE_TYPE)
            upload_mission(link, plan.rally, mission_type=RALLY_TYPE)
            out(f"uploaded {len(plan.fence)} fence items and {len(plan.rally)} rally points")
        result = fly_mission(link, items, takeoff_alt=args.takeoff_alt, track_csv=args.track_csv, out=out)
    reached = ",".join(str(s) for s in result.reached) or "none"
    out(
        f"mission complete: reached items {reached}; max alt {result.max_alt_m:.1f} m; "
        f"{result.wall_s:.1f} s" + (f"; {result.track_rows} track rows in {args.track_csv}" if args.track_csv else "")
    )
    return EXIT_OK


def cmd_altitude_ramp(args: argparse.Namespace) -> int:
    from gcs_tools.ramp import altitude_ramp
    from gcs_tools.track import recording_track

    with connect(args) as link, recording_track(link, args.track_csv):
        result = altitude_ramp(link, args.to, args.rate, hold=args.hold, frame=args.frame, out=out)
    out(
        f"reached {result.final_alt_m:.2f} m (target {result.target_alt_m:g} m) after "
        f"{result.ramp_vehicle_s:.1f} vehicle s, {result.setpoints_sent} setpoints"
    )
    return EXIT_OK


def cmd_params_get(args: argparse.Namespace) -> int:
    from gcs_tools.params import normalize_name, read_param

    names = [normalize_name(n) for n in args.names]
    with connect(args) as link:
        for name in names:
            param = read_param(link, name)
            out(f"{param.name} {format_param_value(param.value)}")
    return EXIT_OK


def cmd_params_set(args: argparse.Namespace) -> int:
    from gcs_tools.params import normalize_name, set_param

    name = normalize_name(args.name)
    with connect(args) as link:
        value = set_param(link, name, args.value)
    out(f"{name} {format_param_value(value)}")
    return EXIT_OK


def cmd_params_dump(args: argparse.Namespace) -> int:
    from gcs_tools.params import fetch_all_params, format_param_file, save_param_file

    with connect(args) as link:
        params = fetch_all_params(link, timeout=link.remaining() or 120.0)
    if args.file == "-":
        sys.stdout.write(format_param_file(params))
        sys.stdout.flush()
    else:
        save_param_file(args.file, params)
        out(f"saved {len(params)} parameters to {args.file}")
    return EXIT_OK


def cmd_params_load(args: argparse.Namespace) -> int:
    from gcs_tools.params import load_param_file, set_param

    wanted = load_param_file(args.file)
    refused = 0
    with connect(args) as link:
        for name, value in wanted.items():
            try:
                set_param(link, name, value)
            except ParamRefusedError as exc:
                err(str(exc))
                refused += 1
    out(f"set {len(wanted) - refused}/{len(wanted)} parameters from {args.file}")
    return EXIT_FAILURE if refused else EXIT_OK


def cmd_monitor(args: argparse.Namespace) -> int:
    from gcs_tools.monitor import run_monitor

    with connect(args) as link:
        if args.count is None:
            # Without --count, --timeout is how long to watch: ending then is success.
            duration = link.remaining()
            link.set_deadline(None)
            run_monitor(link, out, duration=duration)
        else:
            run_monitor(link, out, count=args.count)
    return EXIT_OK


def _until_signalled(run, *args, **kw):
    """run(*args, stop=EVENT, out=out, **kw), EVENT set by SIGINT/SIGTERM (record, replay)."""
    import threading

    from gcs_tools.record import stop_on_signals

    stop = threading.Event()
    with stop_on_signals(stop):
        return run(*args, stop=stop, out=out, **kw)


def cmd_record(args: argparse.Namespace) -> int:
    from gcs_tools.record import record

    result = _until_signalled(
        record,
        args.connect,
        args.file,
        duration=args.duration,
        source_system=args.source_system,
        source_component=args.source_component,
        stream_rate_hz=args.rate,
        signing_key=optional_key(args.signing_key),
    )
    vehicles = ", ".join(str(v) for v in result.vehicles) or "none"
    out(
        f"recorded {result.received} messages received and {result.sent} sent in "
        f"{result.wall_s:.1f} s to {result.path} (vehicles: {vehicles}"
        + (f"; {result.bad_data} bad data" if result.bad_data else "")
        + ")"
    )
    return EXIT_OK


def cmd_summary(args: argparse.Namespace) -> int:
    from gcs_tools.summary import format_summary, summarize

    out(format_summary(summarize(args.file)))
    return EXIT_OK


def cmd_compare(args: argparse.Namespace) -> int:
    from gcs_tools.tlog import TlogError
    from gcs_tools.tlogcompare import (
        ToleranceError,
        compare_tlogs,
        load_tolerance_file,
        plot_comparison,
        tolerances_from,
    )

    try:
        tolerances = load_tolerance_file(args.config) if args.config else {}
        tolerances.update(tolerances_from(args.tol))
        if args.fields is not None:
            # Fields given explicitly: the config file may hold tolerances for others.
            from_config = set(tolerances) - {t.partition("=")[0].strip() for t in args.tol}
            tolerances = {k: v for k, v in tolerances.items() if k in args.fields or k not in from_config}
        window = dict(align=args.align, start_s=args.start_s, end_s=args.end_s, time_tol_s=args.time_tol_s)
        result = compare_tlogs(args.run, args.reference, fields=args.fields, tolerances=tolerances, **window)
    except (ToleranceError, TlogError, ValueError) as exc:
        err(str(exc))
        return EXIT_USAGE
    except OSError as exc:
        err(f"{exc.filename or ''}: {exc.strerror or exc}" if exc.filename else str(exc))
        return EXIT_USAGE
    out(result.format_report())
    if args.plot:
        try:
            plot_comparison(result, args.plot)
        except OSError as exc:
            err(f"cannot write --plot {args.plot}: {exc.strerror or exc}")
            return EXIT_USAGE
        out(f"plot: {args.plot}")
    return EXIT_OK if result.passed else EXIT_FAILURE


def cmd_replay(args: argparse.Namespace) -> int:
    from gcs_tools.replay import replay

    result = _until_signalled(
        replay, args.file, args.mavlink, speed=args.speed, loop=args.loop, signing_key=optional_key(args.signing_key)
    )
    out(
        f"sent {result.sent} packets of vehicle sysid {result.vehicle_sysid} in "
        f"{result.wall_s:.1f} s ({result.passes} complete pass"
        + ("es" if result.passes != 1 else "")
        + ("; interrupted" if result.stopped else "")
        + (f"; {result.unsignable} of unknown message ids left out, they cannot be signed" if result.unsignable else "")
        + ")"
    )
    return EXIT_OK


def cmd_can_monitor(args: argparse.Namespace) -> int:
    import can

    from autopilot.can_mirror.buses import BusUnavailableError, UnknownBusSpecError
    from gcs_tools.can_monitor import monitor_spec
    from gcs_tools.errors import EXIT_LINK

    try:
        result = monitor_spec(
            args.bus,
            out,
            csv_path=args.csv,
            count=args.count,
            duration=args.duration,
            mavcan_bus=args.mavcan_bus,
            signing_key=optional_key(args.signing_key),
            **_ids(args),
        )
    except UnknownBusSpecError as exc:
        err(str(exc))
        return EXIT_USAGE
    except BusUnavailableError as exc:
        err(str(exc))
        return EXIT_LINK
    except can.CanError as exc:
        err(f"CAN bus {args.bus!r} failed: {exc}")
        return EXIT_LINK
    if args.csv != "-":
        types = ", ".join(f"{name.rpartition('.')[2]} {n}" for name, n in sorted(result.by_type.items()))
        out(
            f"{result.transfers} transfers ({types or 'none'}), {result.malformed} malformed"
            + (f"; {result.csv_rows} CSV rows in {args.csv}" if args.csv else "")
        )
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; returns the process exit code."""
    try:
        args = parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if args.key in NO_LINK and args.signing_key:
        err(f"{args.key} reads tlog files and sends no MAVLink: --signing-key does not apply to it")
        return EXIT_USAGE
    try:
        return args.func(args)
    except GcsError as exc:
        err(str(exc))
        return exc.exit_code
    except (WaypointFileError, ParamFileError) as exc:  # a bad input file is a bad command-line value
        err(str(exc))
        return EXIT_USAGE
    except FormatError as exc:  # a malformed tlog
        err(str(exc))
        return EXIT_FAILURE
    except ValueError as exc:
        err(str(exc))
        return EXIT_USAGE
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        err(f"{exc.filename}: {exc.strerror}" if exc.filename else str(exc))  # a bad path given
        return EXIT_USAGE
    except OSError as exc:
        err(str(exc))
        return EXIT_FAILURE
    except KeyboardInterrupt:
        err("interrupted")
        return EXIT_INTERRUPTED
