"""Argument parsing of ``python -m gcs_tools``."""

import pytest

from autopilot.sitl.processes import module_argv, run_captured
from gcs_tools import cli
from gcs_tools.connect import DEFAULT_URL


def test_defaults_for_mission_upload():
    args = cli.parse_args(["mission", "upload", "m.waypoints"])
    assert args.func is cli.cmd_mission_upload
    assert args.file == "m.waypoints"
    assert args.connect == DEFAULT_URL == "udpin:0.0.0.0:14550"
    assert (args.source_system, args.source_component) == (255, 190)
    assert (args.target_system, args.target_component) == (1, 1)
    assert args.timeout == 30.0 and args.link_timeout == 5.0


def test_common_options_before_or_after_the_subcommand():
    common = ["--connect", "udpout:127.0.0.1:14551", "--source-system", "200", "--timeout", "7"]
    command = ["mission", "download", "out.txt"]
    before = cli.parse_args([*common, *command])
    after = cli.parse_args([*command, *common])
    for args in (before, after):
        assert args.func is cli.cmd_mission_download
        assert args.connect == "udpout:127.0.0.1:14551"
        assert args.source_system == 200
        assert args.timeout == 7.0


def test_fly_mission_options():
    args = cli.parse_args(
        ["fly-mission", "sq.txt", "--takeoff-alt", "12.5", "--track-csv", "t.csv", "--target-system", "3"]
    )
    assert args.func is cli.cmd_fly_mission
    assert (args.file, args.takeoff_alt, args.track_csv, args.target_system) == ("sq.txt", 12.5, "t.csv", 3)
    assert args.timeout == 600.0
    plain = cli.parse_args(["fly-mission", "sq.txt"])
    assert plain.takeoff_alt is None and plain.track_csv is None


def test_altitude_ramp_options_and_computed_timeout():
    args = cli.parse_args(["altitude-ramp", "--to", "30", "--rate", "1.5"])
    assert (args.to, args.rate, args.hold, args.frame) == (30.0, 1.5, 2.0, "global")
    assert args.timeout == pytest.approx(60 + 3 * (30 / 1.5 + 2))
    down = cli.parse_args(["altitude-ramp", "--to", "-2", "--rate", "1", "--hold", "0", "--frame", "local"])
    assert (down.to, down.hold, down.frame) == (-2.0, 0.0, "local")


def test_params_and_monitor_options():
    get = cli.parse_args(["params", "get", "RTL_ALT", "WPNAV_SPEED"])
    assert get.func is cli.cmd_params_get and get.names == ["RTL_ALT", "WPNAV_SPEED"]
    set_ = cli.parse_args(["params", "set", "RTL_ALT", "-1500.5"])
    assert set_.func is cli.cmd_params_set and (set_.name, set_.value) == ("RTL_ALT", -1500.5)
    exp = cli.parse_args(["params", "set", "RTL_ALT", "--", "-1.5e3"])
    assert exp.value == -1500.0
    dump = cli.parse_args(["params", "dump", "all.parm"])
    assert dump.func is cli.cmd_params_dump and dump.timeout == 120.0
    mon = cli.parse_args(["monitor", "--count", "4"])
    assert mon.count == 4 and mon.timeout == 19.0
    assert cli.parse_args(["monitor"]).timeout is None


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["mission"],
        ["mission", "upload"],
        ["fly-mission"],
        ["fly-mission", "f", "--takeoff-alt", "-3"],
        ["altitude-ramp", "--to", "5"],
        ["altitude-ramp", "--to", "5", "--rate", "0"],
        ["altitude-ramp", "--to", "nan", "--rate", "1"],
        ["altitude-ramp", "--to", "5", "--rate", "1", "--frame", "body"],
        ["params", "get"],
        ["params", "set", "RTL_ALT"],
        ["params", "set", "RTL_ALT", "abc"],
        ["monitor", "--count", "0"],
        ["monitor", "--source-system", "0"],
        ["monitor", "--timeout", "-1"],
        ["bogus"],
        ["record"],
        ["record", "f", "--duration", "0"],
        ["record", "f", "--rate", "0"],
        ["summary"],
        ["compare", "a"],
        ["compare", "a", "b", "--align", "never"],
        ["replay"],
        ["replay", "f", "--speed", "-1"],
    ],
)
def test_usage_errors_exit_2(argv, capsys):
    assert cli.main(argv) == 2
    assert "usage:" in capsys.readouterr().err


def test_help_exits_0(capsys):
    assert cli.main(["--help"]) == 0
    text = capsys.readouterr().out
    for command in ("mission", "fly-mission", "altitude-ramp", "params", "monitor"):
        assert command in text


def test_bad_parameter_name_is_usage_error(capsys):
    assert cli.main(["params", "get", "A_NAME_LONGER_THAN_16", "--timeout", "1"]) == 2
    assert "invalid parameter name" in capsys.readouterr().err


def test_missing_file_fails_cleanly(tmp_path, capsys):
    assert (
        cli.main(["mission", "upload", str(tmp_path / "none.txt"), "--timeout", "1"]) == 2
    )  # a bad value on the command line (issue 14)
    assert "No such file" in capsys.readouterr().err


def test_python_dash_m_entry_point():
    done = run_captured(module_argv("gcs_tools", "fly-mission", "--help"), timeout=60)
    assert done.returncode == 0
    assert "--track-csv" in done.stdout and "--takeoff-alt" in done.stdout
