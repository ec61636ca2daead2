"""summary and compare on synthetic flights (built in tmp_path) and on the real ArduPilot
tlog in ../shared/data."""

from __future__ import annotations

import math
import os
import re

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402

from gcs_tools import cli  # noqa: E402
from gcs_tools.summary import format_summary, haversine_m, summarize  # noqa: E402
from gcs_tools.tlog import TlogWriter  # noqa: E402
from gcs_tools.tlogcompare import (  # noqa: E402
    DEFAULT_FIELDS,
    AlignmentError,
    ToleranceError,
    compare_tlogs,
    load_tolerance_file,
    resolve_fields,
)

M = mavlink2
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REAL_TLOG = os.path.join(ROOT, "..", "shared", "data", "arducopter-3.2-bench.tlog")
needs_real_tlog = pytest.mark.skipif(
    not os.path.exists(REAL_TLOG),
    reason=f"real ArduPilot tlog not found at {os.path.normpath(REAL_TLOG)} (CI keeps shared/ beside the clone)",
)

HOME = (-35.3632620, 149.1652370)
GUIDED, AUTO = 4, 3
ARMED = M.MAV_MODE_FLAG_SAFETY_ARMED
BASE = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED


def wrap_pi(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def make_flight(
    path,
    *,
    duration=40.0,
    arm_at=5.0,
    start_us=1_700_000_000_000_000,
    alt_offset=lambda t: 0.0,
    yaw_offset=0.0,
    reached=((5.0, 1), (15.0, 2), (25.0, 3)),
    gcs_junk=False,
    v1=False,
    rate_hz=10,
    hold=None,
):
    """A synthetic ArduCopter tlog: vehicle sysid 1 (quad, ArduPilot) and a GCS (255).

    The flight is a function of the time since arming ``ft``: climb at 2 m/s to 10 m,
    east at 5 m/s for ft 5..15 s (50 m), yaw turning at 0.5 rad/s (wrapping), reaching
    ``reached`` items at the given ft, GUIDED until ft 5 then AUTO, disarm at ft 30.
    ``alt_offset(t)`` adds metres at log time t (seconds from the first record);
    ``hold=(ft, s)`` freezes the flight for s seconds at ft (what comes after is s late).
    """
    if hold is not None:
        reached = tuple((f + hold[1] if f > hold[0] else f, seq) for f, seq in reached)
    vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
    gcs = M.MAVLink(None, srcSystem=255, srcComponent=190)
    pending = sorted(reached)
    with TlogWriter(path) as w:
        steps = int(duration * rate_hz)
        for i in range(steps + 1):
            t = i / rate_hz
            ts = start_us + int(round(t * 1e6))
            ft = t - arm_at
            if hold is not None and ft > hold[0]:
                ft = max(hold[0], ft - hold[1])
            armed = 0 <= ft < 30
            alt = min(10.0, max(0.0, 2.0 * ft)) if ft >= 0 and ft < 30 else 0.0
            alt += alt_offset(t)
            east = min(50.0, max(0.0, 5.0 * (ft - 5.0)))
            moving = 5.0 <= ft < 15.0
            lat = HOME[0]
            lon = HOME[1] + math.degrees(east / (6371008.8 * math.cos(math.radians(HOME[0]))))
            yaw = wrap_pi(0.5 * max(ft, 0.0) + yaw_offset)

            def emit(mav, msg):
                w.write(ts, msg.pack(mav, force_mavlink1=v1))

            if i % rate_hz == 0:
                mode = AUTO if ft >= 5 else GUIDED
                emit(
                    vehicle,
                    M.MAVLink_heartbeat_message(
                        M.MAV_TYPE_QUADROTOR,
                        M.MAV_AUTOPILOT_ARDUPILOTMEGA,
                        BASE | (ARMED if armed else 0),
                        mode,
                        M.MAV_STATE_ACTIVE if armed else M.MAV_STATE_STANDBY,
                        3,
                    ),
                )
                emit(
                    gcs,
                    M.MAVLink_heartbeat_message(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE, 3),
                )
            boot_ms = int(t * 1000)
            emit(
                vehicle,
                M.MAVLink_global_position_int_message(
                    boot_ms,
                    int(round(lat * 1e7)),
                    int(round(lon * 1e7)),
                    int((584.0 + alt) * 1000),
                    int(round(alt * 1000)),
                    500 if moving else 0,
                    0,
                    0,
                    int(math.degrees(yaw) % 360 * 100),
                ),
            )
            emit(
                vehicle,
                M.MAVLink_attitude_message(boot_ms, 0.05 * math.sin(t), 0.02, yaw, 0.0, 0.0, 0.5 if ft >= 0 else 0.0),
            )
            emit(
                vehicle,
                M.MAVLink_vfr_hud_message(
                    0.0, 5.0 if moving else 0.0, int(math.degrees(yaw) % 360), 50 if armed else 0, alt, 0.0
                ),
            )
            if gcs_junk:  # nonsense from the GCS's sysid: must be ignored
                emit(gcs, M.MAVLink_global_position_int_message(boot_ms, 0, 0, 0, 123_000, 0, 0, 0, 0))
            while pending and pending[0][0] + arm_at <= t:
                emit(vehicle, M.MAVLink_mission_item_reached_message(pending.pop(0)[1]))
            if i == 3:
                emit(vehicle, M.MAVLink_statustext_message(M.MAV_SEVERITY_INFO, b"synthetic flight", 0, 0))
    return str(path)


@pytest.fixture
def ref(tmp_path):
    return make_flight(tmp_path / "ref.tlog")


# -- summary -------------------------------------------------------------------------


def test_summary_of_a_synthetic_flight(ref, capsys):
    s = summarize(ref)
    assert s.duration_s == pytest.approx(40.0)
    assert (s.vehicle.sysid, s.vehicle.type, s.vehicle.autopilot) == (1, 2, 3)
    assert s.other_systems == {255: M.MAV_TYPE_GCS}
    assert [m.name for m in s.modes] == ["GUIDED", "AUTO"]
    assert s.mode_totals() == pytest.approx({"GUIDED": 10.0, "AUTO": 30.0})
    assert s.arming == [(pytest.approx(5.0), True), (pytest.approx(35.0), False)]
    assert [seq for _t, seq in s.reached] == [1, 2, 3]
    assert [t for t, _seq in s.reached] == pytest.approx([10.0, 20.0, 30.0])
    assert s.max_rel_alt_m == pytest.approx(10.0) and s.alt_source == "GLOBAL_POSITION_INT.relative_alt"
    assert s.max_groundspeed_mps == pytest.approx(5.0)
    assert s.distance_m == pytest.approx(50.0, abs=0.1)
    assert len(s.statustexts) == 1 and s.counts["ATTITUDE"] == 401
    assert s.rate_hz("ATTITUDE") == pytest.approx(10.0, rel=0.01)

    assert cli.main(["summary", ref]) == 0
    text = capsys.readouterr().out
    for expected in (
        "duration: 40.00 s",
        "vehicle: sysid 1 compid 1, type 2 (QUADROTOR), autopilot 3",
        "modes: GUIDED 10.0 s, AUTO 30.0 s",
        "armed at t=5.00 s, disarmed at t=35.00 s",
        "mission items reached: 1 at t=10.00 s, 2 at t=20.00 s, 3 at t=30.00 s",
        "max relative altitude: 10.00 m",
        "max ground speed: 5.00 m/s",
        "distance flown: 50.0 m",
        "STATUSTEXT: 1",
        "ATTITUDE",
    ):
        assert expected in text, expected


def test_haversine():
    assert haversine_m(0, 0, 0, 1) == pytest.approx(111195, rel=1e-4)
    assert haversine_m(*HOME, *HOME) == 0.0


def test_summary_of_missing_and_bad_files(tmp_path, capsys):
    assert cli.main(["summary", str(tmp_path / "none.tlog")]) == 2  # a bad path is a bad value (issue 14)
    assert "No such file" in capsys.readouterr().err
    junk = tmp_path / "junk.tlog"
    junk.write_bytes(b"not a log" * 50)
    assert cli.main(["summary", str(junk)]) == 1
    assert "not a tlog" in capsys.readouterr().err


@needs_real_tlog
def test_summary_of_the_real_arducopter_tlog(capsys):
    s = summarize(REAL_TLOG)
    assert s.messages == 2632 and s.bad_bytes == 0
    assert s.duration_s == pytest.approx(52.466, abs=0.01)
    assert (s.vehicle.sysid, s.vehicle.compid, s.vehicle.type, s.vehicle.autopilot) == (1, 1, 2, 3)
    assert s.other_systems == {255: M.MAV_TYPE_GCS}
    assert [m.name for m in s.modes] == ["STABILIZE"]
    assert s.modes[0].start_s == pytest.approx(4.643, abs=0.01)
    assert s.arming == [] and s.reached == []
    assert s.max_rel_alt_m == pytest.approx(6.44)  # bench baro drift
    assert s.max_groundspeed_mps == 0.0
    assert s.distance_m is None  # no GPS fix on the bench
    assert len(s.statustexts) == 6 and "ArduCopter V3.2-dev" in s.statustexts[1][2]
    assert s.counts["PARAM_VALUE"] == 281 and s.counts["HEARTBEAT"] == 97
    assert s.rate_hz("ATTITUDE") == pytest.approx(140 / 52.466, rel=1e-3)
    text = format_summary(s)
    assert "messages by type (top 15 of 21):" in text
    assert len(re.findall(r"^  [A-Z_]+ +\d+ +[\d.]+/s$", text, re.M)) == 15
    assert cli.main(["summary", REAL_TLOG]) == 0
    out = capsys.readouterr().out
    assert "duration: 52.47 s" in out and "messages: 2632" in out
    assert "type 2 (QUADROTOR), autopilot 3 (ARDUPILOTMEGA)" in out
    assert "STABILIZE" in out and "arming: never armed" in out


# -- compare ---------------------------------------------------------------------------


def test_identical_flights_pass(ref, tmp_path, capsys):
    result = compare_tlogs(ref, ref)
    assert result.passed
    assert [f.name for f in result.fields] == list(DEFAULT_FIELDS)
    for f in result.fields:
        assert f.max_dev == 0 and f.first_fail_s is None and f.passed, f
        assert f.samples > 0
    assert result.field("mission_events").samples == 3
    assert result.failure_message() == "all 8 fields within tolerance"
    assert cli.main(["compare", ref, ref]) == 0
    out = capsys.readouterr().out
    assert "PASSED: all 8 fields within tolerance" in out


def test_altitude_offset_after_10s_fails_on_relative_alt(ref, tmp_path, capsys):
    run = make_flight(tmp_path / "run.tlog", alt_offset=lambda t: 3.0 if t >= 10.0 else 0.0)
    result = compare_tlogs(run, ref)
    assert not result.passed
    assert [f.name for f in result.failed] == ["GLOBAL_POSITION_INT.relative_alt"]
    alt = result.field("GLOBAL_POSITION_INT.relative_alt")
    assert alt.first_fail_s == pytest.approx(10.0, abs=0.11)
    assert alt.max_dev == pytest.approx(3.0, abs=1e-3) and alt.tolerance == 1.0
    assert alt.rms_dev < alt.max_dev
    assert (alt.first_fail_value, alt.first_fail_reference) == (pytest.approx(13.0), pytest.approx(10.0))
    assert re.fullmatch(
        r"GLOBAL_POSITION_INT\.relative_alt at t=10\.\d\d s: value 13\.00, reference 10\.00, "
        r"tolerance 1\.00",
        result.failure_message(),
    )

    assert cli.main(["compare", run, ref]) == 1
    out = capsys.readouterr().out
    assert "FAILED: 1 of 8 fields out of tolerance: GLOBAL_POSITION_INT.relative_alt" in out
    assert "GLOBAL_POSITION_INT.relative_alt at t=10." in out


def test_tolerance_from_tol_and_config_file(ref, tmp_path, capsys):
    run = make_flight(tmp_path / "run.tlog", alt_offset=lambda t: 3.0 if t >= 10.0 else 0.0)
    assert cli.main(["compare", run, ref, "--tol", "GLOBAL_POSITION_INT.relative_alt=3.5"]) == 0
    assert "PASSED" in capsys.readouterr().out
    loose = tmp_path / "loose.tol"
    loose.write_text("# tolerances\nGLOBAL_POSITION_INT.relative_alt 3.5   # metres\n\nATTITUDE.roll = 0.2\n")
    assert load_tolerance_file(loose) == {"GLOBAL_POSITION_INT.relative_alt": 3.5, "ATTITUDE.roll": 0.2}
    assert cli.main(["compare", run, ref, "--config", str(loose)]) == 0
    capsys.readouterr()
    tight = tmp_path / "tight.tol"
    tight.write_text("GLOBAL_POSITION_INT.relative_alt 2.5\n")
    assert cli.main(["compare", run, ref, "--config", str(tight)]) == 1
    assert "tolerance 2.50" in capsys.readouterr().out
    # --tol wins over --config
    assert cli.main(["compare", run, ref, "--config", str(tight), "--tol", "GLOBAL_POSITION_INT.relative_alt=4"]) == 0
    capsys.readouterr()
    # the API: tolerances override the defaults
    assert compare_tlogs(run, ref, tolerances={"GLOBAL_POSITION_INT.relative_alt": 3.5}).passed


def test_extra_fields_and_explicit_field_lists(ref, tmp_path, capsys):
    run = make_flight(tmp_path / "run.tlog", alt_offset=lambda t: 3.0 if t >= 10.0 else 0.0)
    only = compare_tlogs(run, ref, fields=["ATTITUDE.roll", "mission_events"])
    assert only.passed and [f.name for f in only.fields] == ["ATTITUDE.roll", "mission_events"]
    extra = compare_tlogs(run, ref, tolerances={"VFR_HUD.alt": 0.5})
    assert extra.field("VFR_HUD.alt").first_fail_s == pytest.approx(10.0, abs=0.11)
    assert len(extra.fields) == 9
    assert cli.main(["compare", run, ref, "--fields", "VFR_HUD.climb", "--tol", "VFR_HUD.climb=0.1"]) == 0
    capsys.readouterr()


def test_alignment_by_arming_shifts_the_flights(tmp_path):
    ref = make_flight(tmp_path / "ref.tlog", arm_at=5.0, duration=40.0)
    run = make_flight(tmp_path / "run.tlog", arm_at=9.0, duration=44.0, start_us=1_700_000_123_456_789)
    by_time = compare_tlogs(run, ref, align="time")
    assert not by_time.passed
    assert "GLOBAL_POSITION_INT.relative_alt" in [f.name for f in by_time.failed]
    by_arm = compare_tlogs(run, ref, align="arm")
    assert by_arm.passed, by_arm.failure_message()
    assert (by_arm.run_t0_s, by_arm.ref_t0_s) == (pytest.approx(9.0), pytest.approx(5.0))
    assert by_arm.field("GLOBAL_POSITION_INT.lon").max_dev < 0.01
    assert by_arm.field("mission_events").passed
    by_reached = compare_tlogs(run, ref, align="first-reached")
    assert by_reached.passed and by_reached.run_t0_s == pytest.approx(14.0)
    assert cli.main(["compare", run, ref, "--align", "arm"]) == 0
    assert cli.main(["compare", run, ref]) == 1


def test_each_reached_realigns_every_leg(ref, tmp_path):
    # item 2 is reached 0.6 s late and everything after it is 0.6 s late: aligned on the
    # first item only, the landing at ft 30 comes 0.6 s late (10 m of altitude off); realigned
    # at every item the legs match
    run = make_flight(tmp_path / "late.tlog", hold=(14.9, 0.6))
    fields = ["GLOBAL_POSITION_INT.relative_alt", "GLOBAL_POSITION_INT.lon", "mission_events"]
    first = compare_tlogs(run, ref, fields=fields, align="first-reached")
    assert [f.name for f in first.failed] == ["GLOBAL_POSITION_INT.relative_alt"]
    assert first.field("GLOBAL_POSITION_INT.relative_alt").first_fail_s == pytest.approx(25.0, abs=0.11)
    each = compare_tlogs(run, ref, fields=fields, align="each-reached")
    assert each.passed, each.failure_message()
    assert each.field("GLOBAL_POSITION_INT.relative_alt").max_dev < 0.01
    assert cli.main(["compare", run, ref, "--align", "each-reached", "--fields", *fields]) == 0
    # a run that skips item 2 keeps its first shift from there on, and its events fail
    skipped = make_flight(tmp_path / "skip.tlog", reached=((5.0, 1), (25.0, 3)))
    result = compare_tlogs(skipped, ref, fields=fields, align="each-reached")
    assert [f.name for f in result.failed] == ["mission_events"]


def test_mission_events_mismatch_fails(ref, tmp_path):
    run = make_flight(tmp_path / "run.tlog", reached=((5.0, 1), (25.0, 3)))
    result = compare_tlogs(run, ref)
    assert [f.name for f in result.failed] == ["mission_events"]
    events = result.field("mission_events")
    assert events.first_fail_s == pytest.approx(20.0, abs=0.11)  # item 2 at ft 15 s, armed at 5 s
    assert (events.first_fail_value, events.first_fail_reference) == (3, 2)
    assert events.max_dev == 2  # positions 1 and 2 differ
    message = result.failure_message()
    assert message.startswith("mission_events at t=20.00 s:")
    assert "value 3, reference 2, tolerance 0.00" in message
    assert "run reached [1, 3], reference reached [1, 2, 3]" in message
    missing = make_flight(tmp_path / "short.tlog", reached=((5.0, 1), (15.0, 2)))
    tail = compare_tlogs(missing, ref).field("mission_events")
    assert not tail.passed and (tail.first_fail_value, tail.first_fail_reference) == (None, 3)
    assert "value none, reference 3" in tail.failure_message()


def test_yaw_is_compared_across_the_wrap(ref, tmp_path):
    run = make_flight(tmp_path / "run.tlog", yaw_offset=0.15)
    yaw = compare_tlogs(run, ref).field("ATTITUDE.yaw")
    assert yaw.passed and yaw.max_dev == pytest.approx(0.15, abs=0.01)
    worse = make_flight(tmp_path / "worse.tlog", yaw_offset=-0.3)
    yaw = compare_tlogs(worse, ref).field("ATTITUDE.yaw")
    assert not yaw.passed and yaw.max_dev == pytest.approx(0.3, abs=0.01)
    assert yaw.first_fail_s == pytest.approx(0.0)


def test_only_the_vehicles_messages_are_compared(ref, tmp_path):
    run = make_flight(tmp_path / "run.tlog", gcs_junk=True, v1=True)  # and MAVLink 1
    result = compare_tlogs(run, ref)
    assert result.passed, result.failure_message()
    assert result.run_vehicle.sysid == 1


def test_plot_is_written(ref, tmp_path, capsys):
    run = make_flight(tmp_path / "run.tlog", alt_offset=lambda t: 3.0 if t >= 10.0 else 0.0)
    png = tmp_path / "cmp.png"
    assert cli.main(["compare", run, ref, "--plot", str(png)]) == 1
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"plot: {png}" in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra, text",
    [
        (["--fields", "ATTITUDE.rol"], "ATTITUDE has fields"),
        (["--fields", "NOPE.x"], "no message NOPE"),
        (["--fields", "VFR_HUD.climb"], "no tolerance for VFR_HUD.climb"),
        (["--tol", "ATTITUDE.roll"], "expected FIELD=VALUE"),
        (["--tol", "ATTITUDE.roll=-1"], "finite number >= 0"),
        (["--tol", "mission_events=1"], "must match exactly"),
        (["--fields", "ATTITUDE.roll", "--tol", "ATTITUDE.yaw=1"], "not among the compared fields"),
        (["--align", "arm"], "cannot align by arm"),
        (["--align", "sideways"], "invalid choice"),
    ],
)
def test_compare_usage_errors_exit_2(tmp_path, capsys, extra, text):
    never_armed = make_flight(tmp_path / "ground.tlog", arm_at=100.0, duration=5.0)
    assert cli.main(["compare", never_armed, never_armed, *extra]) == 2
    assert text in capsys.readouterr().err


def test_compare_file_errors_exit_2(ref, tmp_path, capsys):
    assert cli.main(["compare", str(tmp_path / "none.tlog"), ref]) == 2
    assert "No such file" in capsys.readouterr().err
    junk = tmp_path / "junk.tlog"
    junk.write_bytes(b"junk" * 100)
    assert cli.main(["compare", ref, str(junk)]) == 2
    assert "not a tlog" in capsys.readouterr().err
    bad = tmp_path / "bad.tol"
    bad.write_text("GLOBAL_POSITION_INT.relative_alt\n")
    assert cli.main(["compare", ref, ref, "--config", str(bad)]) == 2
    assert "bad.tol:1: expected 'FIELD TOLERANCE'" in capsys.readouterr().err
    assert cli.main(["compare", ref, ref, "--config", str(tmp_path / "none.tol")]) == 2
    gcs_only = tmp_path / "gcs.tlog"
    with TlogWriter(gcs_only) as w:
        w.write(1, M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(M.MAVLink(None, 255, 190)))
    assert cli.main(["compare", str(gcs_only), ref]) == 2
    assert "no vehicle in the log" in capsys.readouterr().err


def test_api_errors_are_specific(ref):
    with pytest.raises(AlignmentError, match="no MISSION_ITEM_REACHED"):
        compare_tlogs(
            ref, make_flight(os.path.join(os.path.dirname(ref), "nr.tlog"), reached=()), align="first-reached"
        )
    with pytest.raises(ToleranceError, match="no tolerance"):
        resolve_fields(["ATTITUDE.rollspeed"], None)
    with pytest.raises(ValueError, match="unknown alignment"):
        compare_tlogs(ref, ref, align="sideways")


@needs_real_tlog
def test_the_real_tlog_compared_with_itself():
    result = compare_tlogs(REAL_TLOG, REAL_TLOG)
    assert result.passed
    assert result.ref_vehicle.sysid == 1
    assert result.field("ATTITUDE.roll").samples == 140
    lat = result.field("GLOBAL_POSITION_INT.lat")
    assert lat.samples == 0 and "no samples in the reference" in lat.note  # no GPS fix


def test_from_compares_only_after_the_given_aligned_time(ref, tmp_path, capsys):
    # an altitude difference before t = 8 s (say, a GCS-paced start) and none after it
    run = make_flight(tmp_path / "run.tlog", alt_offset=lambda t: 3.0 if t < 8.0 else 0.0)
    assert not compare_tlogs(run, ref).passed
    later = compare_tlogs(run, ref, start_s=8.0)
    assert later.passed
    assert later.field("GLOBAL_POSITION_INT.relative_alt").max_dev == pytest.approx(0.0, abs=1e-3)
    assert cli.main(["compare", run, ref, "--from", "8"]) == 0
    assert cli.main(["compare", run, ref, "--from", "5"]) == 1


def test_until_compares_only_up_to_the_given_aligned_time(ref, tmp_path, capsys):
    # an altitude difference from t = 20 s on (say, a noise-driven last stretch), none before
    run = make_flight(tmp_path / "run.tlog", alt_offset=lambda t: 3.0 if t >= 20.0 else 0.0)
    assert "GLOBAL_POSITION_INT.relative_alt" in [f.name for f in compare_tlogs(run, ref).failed]
    earlier = compare_tlogs(run, ref, end_s=19.0)
    assert earlier.passed
    assert earlier.field("GLOBAL_POSITION_INT.relative_alt").max_dev == pytest.approx(0.0, abs=1e-3)
    assert earlier.field("GLOBAL_POSITION_INT.relative_alt").note == ""  # the window is not a coverage gap
    assert not compare_tlogs(run, ref, start_s=5.0, end_s=25.0).passed
    assert cli.main(["compare", run, ref, "--until", "19"]) == 0
    assert cli.main(["compare", run, ref, "--until", "25"]) == 1
    with pytest.raises(ToleranceError, match="window is empty"):
        compare_tlogs(run, ref, start_s=10.0, end_s=10.0)
    assert cli.main(["compare", run, ref, "--from", "10", "--until", "5"]) == 2


def test_time_tolerance_lets_the_run_lead_or_lag_but_not_deviate(ref, tmp_path, capsys):
    # armed 0.5 s late, compared on the log's own clock: 2.5 m east of the reference at 5 m/s
    # (recorded 1 s longer, so that the run covers the reference's last samples shifted)
    late = make_flight(tmp_path / "late.tlog", arm_at=5.5, duration=41.0)
    early = make_flight(tmp_path / "early.tlog", arm_at=4.5)
    for run in (late, early):
        assert "GLOBAL_POSITION_INT.lon" in [f.name for f in compare_tlogs(run, ref).failed]
        assert not compare_tlogs(run, ref, time_tol_s=0.3).passed  # less than the shift: still fails
        tube = compare_tlogs(run, ref, time_tol_s=0.5)
        assert tube.passed, tube.failure_message()
        assert tube.field("GLOBAL_POSITION_INT.lon").max_dev < 0.05
        assert tube.field("ATTITUDE.yaw").max_dev < 0.01  # wrap-aware through the shift
    # an amplitude error is not a time shift: 3 m of altitude fails whatever the allowance
    higher = make_flight(tmp_path / "higher.tlog", alt_offset=lambda t: 3.0 if t > 20 else 0.0)
    assert "GLOBAL_POSITION_INT.relative_alt" in [f.name for f in compare_tlogs(higher, ref, time_tol_s=2.0).failed]
    assert cli.main(["compare", late, ref, "--time-tol", "0.5"]) == 0
    assert cli.main(["compare", late, ref, "--time-tol", "0.3"]) == 1
    assert cli.main(["compare", late, ref, "--time-tol", "-1"]) == 2
    assert "time tolerance must be a finite number of seconds >= 0" in capsys.readouterr().err
