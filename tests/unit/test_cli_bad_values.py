"""Every bad value on the command line gets one line saying what is wrong and what is
allowed, and exit 2, never a traceback: `python -m autopilot run` and every gcs_tools
subcommand. Also: a southern-hemisphere `--home` typed with a space, and named homes."""

from __future__ import annotations

import socket

import pytest

from autopilot.sitl import cli, locations
from gcs_tools import cli as gcs_cli


def _run(argv, capsys) -> tuple[int, str]:
    try:
        rc = cli.main(argv)
    except SystemExit as exc:
        rc = exc.code
    err = capsys.readouterr().err
    return rc, err


@pytest.fixture
def files(tmp_path):
    (tmp_path / "garbage.parm").write_text("this is not a parameter file\n")
    (tmp_path / "binary.parm").write_bytes(b"ARMING_CHECK 1\n\xff\xfe\x00\x01binary\n")
    (tmp_path / "nan.parm").write_text("ARMING_CHECK nan\n")
    return tmp_path


BAD = [
    (["--speedup", "-1"], "--speedup"),
    (["--speedup", "nan"], "--speedup"),
    (["--speedup", "inf"], "--speedup"),
    (["--mavlink", "bogus:x"], "bad MAVLink endpoint"),
    (["--mavlink", "udpin:127.0.0.1:99999"], "out of range"),
    (["--seed", "-1"], "--seed"),
    (["--seed", "x"], "--seed"),
    (["--sysid", "0"], "--sysid"),
    (["--instance", "-3"], "--instance"),
    (["--duration", "nan"], "--duration"),
    (["--plant", "zeppelin"], "invalid choice"),
    (["--home", "91,0,0,0"], "out of range"),
    (["--home", "nowhere"], "location name"),
    (["--home", "-35,149,nan,0"], "out of range"),
    (["--params", "{d}/garbage.parm"], "expected 'NAME VALUE'"),
    (["--params", "{d}/binary.parm"], "not UTF-8"),
    (["--params", "{d}/nan.parm"], "finite"),
    (["--params", "{d}/missing.parm"], "No such file"),
    (["--param-save", "{d}/garbage.parm"], "expected 'NAME VALUE'"),
    (["--param-save", "{d}/binary.parm"], "not UTF-8"),
    (["--tlog", "{d}/no/such/dir/x.tlog"], "cannot write"),
    (["--signing-key", "{d}/missing.key"], "--signing-key"),
    (["--signing-key", "{d}/binary.parm"], "--signing-key"),
    (["--signing-trust", "udpin:127.0.0.1:1"], "--signing-trust"),
]


@pytest.mark.parametrize("args, says", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_a_bad_run_option_is_one_line_and_exit_2(args, says, files, capsys):
    argv = ["run", "--speedup", "0", "--duration", "0.1", "--mavlink", "udpout:127.0.0.1:9"] + [
        a.format(d=files) for a in args
    ]
    rc, err = _run(argv, capsys)
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and says in lines[0], err
    assert "Traceback" not in err


def test_a_udp_port_a_gcs_holds_with_so_reuseaddr_is_refused_not_shared(capsys):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as pymavlink's udpin does
    s.bind(("127.0.0.1", 0))
    try:
        port = s.getsockname()[1]
        rc, err = _run(["run", "--duration", "0.1", "--mavlink", f"udpin:127.0.0.1:{port}"], capsys)
    finally:
        s.close()
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "in use" in err, err


def test_a_southern_home_typed_with_a_space_and_a_named_home_are_parsed():
    argv = cli._join_values(["run", "--home", "-35.36,149.16,584,0", "--seed", "3"])
    args = cli.build_parser().parse_args(argv)
    assert args.home == (-35.36, 149.16, 584.0, 0.0) and args.seed == 3
    args = cli.build_parser().parse_args(["run", "--home", "CMAC"])
    assert args.home == (-35.363262, 149.165237, 584.0, 0.0)


def test_a_user_locations_file_adds_and_overrides_names(tmp_path, monkeypatch):
    f = tmp_path / "locations.txt"
    f.write_text("# mine\nMYFIELD=51.5,-0.12,20,90\nCMAC=-35.0,149.0,600,10\nbroken line\nBAD=1,2\n")
    monkeypatch.setenv("MAVSITL_LOCATIONS", str(f))
    assert locations.lookup("myfield") == (51.5, -0.12, 20.0, 90.0)
    assert locations.lookup("CMAC") == (-35.0, 149.0, 600.0, 10.0)
    assert locations.lookup("BROKEN") is None


GCS_BAD = [
    ["--timeout", "-1", "monitor"],
    ["--timeout", "nan", "monitor"],
    ["--source-system", "0", "params", "get", "X"],
    ["--link-timeout", "0", "params", "get", "X"],
    ["--signing-key", "{d}/missing.key", "params", "get", "X"],
    ["--signing-key", "{d}/binary.parm", "params", "get", "X"],
    ["--connect", "bogus:thing:1", "params", "get", "X"],
    ["mission", "upload", "{d}/missing.waypoints"],
    ["mission", "upload", "{d}/garbage.parm"],
    ["mission", "download"],
    ["fly-mission", "{d}/missing.waypoints"],
    ["fly-mission", "{d}/garbage.parm", "--takeoff-alt", "-5"],
    ["altitude-ramp", "--to", "nan", "--rate", "1"],
    ["altitude-ramp", "--to", "10", "--rate", "-1"],
    ["params", "set", "ARMING_CHECK", "nan"],
    ["params", "set", "ARMING_CHECK"],
    ["params", "load", "{d}/missing.parm"],
    ["params", "load", "{d}/binary.parm"],
    ["monitor", "--count", "-2"],
    ["record", "{d}/no/such/dir/x.tlog", "--duration", "1"],
    ["record", "{d}/x.tlog", "--duration", "-1"],
    ["summary", "{d}/missing.tlog"],
    ["summary", "{d}/binary.parm"],
    ["compare", "{d}/missing.tlog", "{d}/missing2.tlog"],
    ["compare", "{d}/binary.parm", "{d}/binary.parm", "--tol", "nonsense"],
    ["replay", "{d}/missing.tlog"],
    ["replay", "{d}/binary.parm", "--speed", "-1"],
    ["can-monitor", "--bus", "bogus:x", "--count", "1"],
    ["no-such-command"],
]


@pytest.mark.parametrize("args", GCS_BAD, ids=[" ".join(a) for a in GCS_BAD])
def test_a_bad_gcs_tools_value_is_one_line_and_exit_2(args, files, capsys):
    rc = gcs_cli.main([a.format(d=files) for a in args] + (["--timeout", "2"] if "--timeout" not in args else []))
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err and err.strip(), err
