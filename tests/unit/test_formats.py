"""formats/ (tlog records, QGC WPL rows, NAME VALUE lines), and the numbers the vehicle keeps
as its own beside pymavlink / python-control, pinned to theirs."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

os.environ["MAVLINK20"] = "1"
import control as ct  # noqa: E402
from pymavlink import mavftp, mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as M  # noqa: E402

from autopilot import mission as mi  # noqa: E402
from autopilot.analysis.metrics import step_metrics  # noqa: E402
from autopilot.mavlink.services.heartbeat import FtpRefusalService  # noqa: E402
from autopilot.params import ParamError, ParamSpec, ParamStore  # noqa: E402
from formats import wpl  # noqa: E402
from formats.errors import FormatError, ParamFileError  # noqa: E402
from formats.paramfile import format_params, iter_pairs  # noqa: E402
from formats.tlog import TlogReader  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "tests", "data")
MISSIONS = os.path.join(ROOT, "missions")


# -- tlog --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["quad_box_pid.tlog", "dora_hover.tlog"])
def test_reader_yields_the_records_pymavlink_reads_from_a_reference_tlog(name):
    path = os.path.join(DATA, name)
    reader = TlogReader(path)
    ours = [(r.timestamp_us, r.msg.get_type(), r.raw) for r in reader]
    log = mavutil.mavlink_connection(path)
    theirs = []
    while (msg := log.recv_msg()) is not None:
        theirs.append((round(msg._timestamp * 1e6), msg.get_type(), bytes(msg.get_msgbuf())))
    log.close()
    assert len(ours) > 1000 and (reader.bad_bytes, reader.unknown) == (0, 0)
    assert ours == theirs


# -- QGC WPL -----------------------------------------------------------------------------------


def test_wpl_command_and_frame_numbers_are_the_dialects():
    assert (wpl.MAV_CMD_NAV_WAYPOINT, wpl.MAV_CMD_NAV_TAKEOFF) == (M.MAV_CMD_NAV_WAYPOINT, M.MAV_CMD_NAV_TAKEOFF)
    assert (wpl.MAV_FRAME_GLOBAL, wpl.MAV_FRAME_GLOBAL_RELATIVE_ALT) == (
        M.MAV_FRAME_GLOBAL,
        M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    )
    assert wpl.FILE_TO_INT_FRAME == {
        M.MAV_FRAME_GLOBAL: M.MAV_FRAME_GLOBAL_INT,
        M.MAV_FRAME_GLOBAL_RELATIVE_ALT: M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        M.MAV_FRAME_GLOBAL_TERRAIN_ALT: M.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    }


def test_a_wpl_row_is_the_vehicles_item_column_for_column():
    path = os.path.join(MISSIONS, "quad_loiter_speed.waypoints")
    items = wpl.load_wpl(path)
    with open(path, encoding="utf-8") as f:
        rows = [line.split() for line in f.read().splitlines()[1:] if line.strip()]
    assert len(rows) == len(items)
    for row, it in zip(rows, items):
        assert isinstance(it, mi.MissionItem)
        assert [it.seq, it.current, it.frame, it.command, it.autocontinue] == [int(row[k]) for k in (0, 1, 2, 3, 11)]
        got = (it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m)
        assert got == tuple(float(v) for v in row[4:11])
        assert (it.lat, it.lon, it.alt) == (it.lat_deg, it.lon_deg, it.alt_m)
    assert {it.command for it in items} >= {mi.NAV_WAYPOINT, mi.DO_CHANGE_SPEED}
    for it in items:
        mi.validate_item(it)
    assert mi.MissionItem(1, mi.NAV_WAYPOINT).frame == M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT


def test_malformed_wpl_is_a_format_error_with_its_line():
    with pytest.raises(FormatError, match=r"m\.txt:2: expected 12 fields, got 3"):
        wpl.parse_wpl("QGC WPL 110\n0\t1\t0\n", path="m.txt")


# -- NAME VALUE --------------------------------------------------------------------------------


def test_pairs_skip_comments_and_blanks_and_split_on_the_given_separators():
    text = "# header\n\nATC_RAT_RLL_P 0.135  # roll\nWPNAV_SPEED,500\n  A=2\n"
    assert list(iter_pairs(text.splitlines(), separators=",=")) == [
        (3, "ATC_RAT_RLL_P", "0.135"),
        (4, "WPNAV_SPEED", "500"),
        (5, "A", "2"),
    ]
    with pytest.raises(ParamFileError, match=r"f:5: expected 'NAME VALUE', got 'A=2'"):
        list(iter_pairs(text.splitlines(), path="f"))


def test_pairs_raise_the_callers_error_with_its_wording():
    with pytest.raises(KeyError, match="p:1: expected 'FIELD TOLERANCE', got 'a b c'"):
        list(iter_pairs(["a b c"], path="p", expected="FIELD TOLERANCE", error=KeyError))


def test_the_vehicle_store_and_the_ground_file_read_the_same_lines(tmp_path):
    from gcs_tools.params import parse_param_file

    path = tmp_path / "p.parm"
    path.write_text("# dump\nGAIN_P,0.25\nGAIN_I 2  # integrator\n", encoding="utf-8")
    store = ParamStore([ParamSpec("GAIN_P", 0.1, 0.0, 1.0, "", "p"), ParamSpec("GAIN_I", 0.0, 0.0, 5.0, "", "i")])
    assert store.load_file(str(path)) == 2
    assert parse_param_file(path.read_text(encoding="utf-8")) == {"GAIN_P": 0.25, "GAIN_I": 2.0}
    assert (store["GAIN_P"], store["GAIN_I"]) == (0.25, 2.0)
    assert format_params({"B": 2.0, "A": 0.1}) == "A 0.1\nB 2\n"
    path.write_text("GAIN_P 0.25 extra\n", encoding="utf-8")
    with pytest.raises(ParamError, match="p.parm:1: expected 'NAME VALUE'"):
        store.load_file(str(path))


def test_cli_answers_a_malformed_file_with_exit_1(tmp_path, capsys):
    from gcs_tools.cli import main

    bad = tmp_path / "bad.tlog"
    bad.write_bytes(b"not a tlog at all" * 10)
    assert main(["summary", str(bad)]) == 1
    assert "not a tlog" in capsys.readouterr().err


# -- numbers kept beside pymavlink (the core may not import it), pinned to its dialect ----------


def test_the_vehicles_mission_numbers_are_the_dialects():
    """autopilot/mission.py is core (no pymavlink): its MAV_CMD, MAV_FRAME and
    MAV_MISSION_RESULT numbers are written out there."""
    for ours, name in (
        (mi.NAV_WAYPOINT, "MAV_CMD_NAV_WAYPOINT"),
        (mi.NAV_LOITER_UNLIM, "MAV_CMD_NAV_LOITER_UNLIM"),
        (mi.NAV_LOITER_TIME, "MAV_CMD_NAV_LOITER_TIME"),
        (mi.NAV_RETURN_TO_LAUNCH, "MAV_CMD_NAV_RETURN_TO_LAUNCH"),
        (mi.NAV_LAND, "MAV_CMD_NAV_LAND"),
        (mi.NAV_TAKEOFF, "MAV_CMD_NAV_TAKEOFF"),
        (mi.DO_JUMP, "MAV_CMD_DO_JUMP"),
        (mi.DO_CHANGE_SPEED, "MAV_CMD_DO_CHANGE_SPEED"),
        (mi.DO_SET_HOME, "MAV_CMD_DO_SET_HOME"),
        (mi.FRAME_GLOBAL, "MAV_FRAME_GLOBAL"),
        (mi.FRAME_MISSION, "MAV_FRAME_MISSION"),
        (mi.FRAME_GLOBAL_RELATIVE_ALT, "MAV_FRAME_GLOBAL_RELATIVE_ALT"),
        (mi.FRAME_GLOBAL_INT, "MAV_FRAME_GLOBAL_INT"),
        (mi.FRAME_GLOBAL_RELATIVE_ALT_INT, "MAV_FRAME_GLOBAL_RELATIVE_ALT_INT"),
    ):
        assert ours == getattr(M, name), name
    results = [n for n in dir(mi) if n.startswith("MISSION_") and isinstance(getattr(mi, n), int)]
    assert len(results) == 16
    for n in results:
        assert getattr(mi, n) == getattr(M, "MAV_" + n), n


@pytest.mark.parametrize(
    "plant,mav_type",
    [
        ("quadcopter", "MAV_TYPE_QUADROTOR"),
        ("b747", "MAV_TYPE_FIXED_WING"),
        ("airship", "MAV_TYPE_AIRSHIP"),
        ("dora", "MAV_TYPE_AIRSHIP"),
    ],
)
def test_vehicle_types_are_the_dialects(plant, mav_type):
    from autopilot.sitl.vehicles import vehicle_class

    assert vehicle_class(plant).MAV_TYPE == getattr(M, mav_type)


def test_mavftp_refusal_codes_are_pymavlinks():
    """pymavlink keeps the FTP error codes in mavftp, which imports mavutil: ours, pinned."""
    assert FtpRefusalService.FILE_NOT_FOUND == mavftp.FtpError.FileNotFound
    assert FtpRefusalService.FAIL == mavftp.FtpError.Fail


# -- step metrics: ours beside python-control's step_info ---------------------------------------


def _second_order(zeta: float, y0: float, step: float):
    t = np.linspace(0.0, 20.0, 2001)
    _, y = ct.step_response(ct.tf([1.0], [1.0, 2 * zeta, 1.0]), t)
    return t, y0 + step * y


@pytest.mark.parametrize("zeta,y0,step", [(0.3, 0.0, 1.0), (0.7, 5.0, -2.0), (1.5, -1.0, 3.0)])
def test_step_metrics_match_control_step_info(zeta, y0, step):
    """step_info assumes a step from 0 and raises IndexError on a response that never reaches
    90 % (ours takes y0 and gives nan), so ours stays; on the same step they agree."""
    t, y = _second_order(zeta, y0, step)
    ours = step_metrics(list(t), list(y), y0, y0 + step, band=0.02)
    info = ct.step_info(y - y0, t, yfinal=step, SettlingTimeThreshold=0.02, RiseTimeLimits=(0.1, 0.9))
    assert ours.rise_s == pytest.approx(info["RiseTime"], abs=1e-12)
    assert ours.settling_s == pytest.approx(info["SettlingTime"], abs=1e-12)
    assert ours.overshoot_pct == pytest.approx(info["Overshoot"], abs=1e-9)


def test_step_metrics_report_nan_where_step_info_fails():
    t = [0.0, 1.0, 2.0, 3.0]
    y = [0.0, 0.2, 0.4, 0.5]
    sm = step_metrics(t, y, 0.0, 1.0)
    assert math.isnan(sm.rise_s) and math.isnan(sm.settling_s)
    with pytest.raises(IndexError):
        ct.step_info(np.array(y), np.array(t), yfinal=1.0)
