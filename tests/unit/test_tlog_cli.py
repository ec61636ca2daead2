"""Argument parsing of the tlog subcommands (record, summary, compare, replay)."""

from autopilot.sitl.processes import module_argv, run_captured
from gcs_tools import cli


def test_record_defaults_and_options():
    args = cli.parse_args(["record", "f.tlog"])
    assert args.func is cli.cmd_record
    assert (args.file, args.connect, args.duration, args.rate) == ("f.tlog", "udpin:0.0.0.0:14550", None, 4)
    assert (args.source_system, args.source_component) == (255, 190)
    args = cli.parse_args(["record", "f.tlog", "--connect", "udpout:127.0.0.1:5", "--duration", "2.5"])
    assert (args.connect, args.duration) == ("udpout:127.0.0.1:5", 2.5)
    before = cli.parse_args(["--connect", "tcp:127.0.0.1:5760", "record", "f.tlog"])
    assert before.connect == "tcp:127.0.0.1:5760"


def test_replay_and_compare_defaults():
    args = cli.parse_args(["replay", "f.tlog"])
    assert args.func is cli.cmd_replay
    assert (args.mavlink, args.speed, args.loop) == ("udpout:127.0.0.1:14550", 1.0, False)
    assert cli.parse_args(["replay", "f.tlog", "--speed", "0", "--loop"]).speed == 0.0
    args = cli.parse_args(["compare", "a.tlog", "b.tlog"])
    assert args.func is cli.cmd_compare
    assert (args.run, args.reference, args.align, args.fields, args.tol, args.config, args.plot) == (
        "a.tlog",
        "b.tlog",
        "time",
        None,
        [],
        None,
        None,
    )
    args = cli.parse_args(
        [
            "compare",
            "a",
            "b",
            "--tol",
            "ATTITUDE.roll=1",
            "VFR_HUD.alt=2",
            "--tol",
            "ATTITUDE.yaw=3",
            "--fields",
            "ATTITUDE.roll",
            "--align",
            "arm",
        ]
    )
    assert args.tol == ["ATTITUDE.roll=1", "VFR_HUD.alt=2", "ATTITUDE.yaw=3"]
    assert (args.fields, args.align) == (["ATTITUDE.roll"], "arm")
    assert cli.parse_args(["summary", "x.tlog"]).func is cli.cmd_summary


# the tlog commands' usage errors (exit 2) are among test_gcs_tools_cli.test_usage_errors_exit_2


def test_help_lists_and_explains_the_tlog_commands(capsys):
    assert cli.main(["--help"]) == 0
    text = capsys.readouterr().out
    for command in ("record", "summary", "compare", "replay", "mission", "monitor"):
        assert command in text
    assert cli.main(["compare", "--help"]) == 0
    text = capsys.readouterr().out
    assert "FIELD TOLERANCE" in text and "GLOBAL_POSITION_INT.relative_alt 1" in text
    assert "mission_events" in text and "exit 0" in text.lower().replace("\n", " ")


def test_python_dash_m_replay_help():
    done = run_captured(module_argv("gcs_tools", "replay", "--help"), timeout=60)
    assert done.returncode == 0 and "--speed" in done.stdout and "--loop" in done.stdout
