"""Re-fly this project's reference flights over UDP and compare them with the recorded
tlogs in tests/data, through the pytest plugin (autopilot/sitl/pytest_plugin.py): one per
vehicle (quadcopter box mission under both laws, airship ramp, DORA hover, 747 waypoints).

Re-record with:  ./run-tests tests/e2e/test_reference_flights.py --mavsitl-rerecord"""

from __future__ import annotations

import os

import pytest

from autopilot.sitl.processes import module_argv, run_captured
from autopilot.sitl.pytest_plugin import assert_matches_reference, rerecording
from gcs_tools.tlog import load_tlog
from gcs_tools.tlogcompare import MISSION_EVENTS

pytestmark = pytest.mark.e2e

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "tests", "data")
BOX = os.path.join(ROOT, "missions", "quad_box_30m.waypoints")
B747_LEGS = os.path.join(ROOT, "missions", "b747_two_legs.waypoints")
AIRSHIP_PROFILE = os.path.join(ROOT, "missions", "airship_altitude_profile.waypoints")


def gcs(v, *args: str, timeout_s: float = 100) -> None:
    res = run_captured(
        module_argv("gcs_tools", *args, "--connect", v.connect_url, "--timeout", str(timeout_s)),
        cwd=ROOT,
        timeout=timeout_s + 30,
    )
    assert res.returncode == 0, res.stdout + res.stderr


def fly(v, mission: str, timeout_s: float = 100) -> None:
    gcs(v, "fly-mission", mission, timeout_s=timeout_s)


def flies_as_its_reference(v, mission: str, reference: str, timeout_s: float = 100, **compare) -> None:
    """Fly the mission with gcs_tools, stop the vehicle (exit 0) and compare its tlog with the
    reference in tests/data (assert_matches_reference's options; aligned on the first item
    reached unless told otherwise)."""
    fly(v, mission, timeout_s)
    assert v.stop() == 0
    assert_matches_reference(v.tlog, os.path.join(DATA, reference), **{"align": "first-reached", **compare})


# The box flights are aligned on their first MISSION_ITEM_REACHED, but the sim time at which
# that comes depends on the GCS's wall-clock pacing of arm and takeoff (it varied by 3 s
# between runs), so the flight meets other sensor noise draws, and each corner may come a
# GPS or telemetry period early or late (measured: item 3 reached 17.76 s vs 18.00 s after
# item 1). At a corner the roll swings 0.6 rad in half a second, so that shift alone read as
# a 0.16 rad roll error (stop 19). So the box flights are re-aligned at every item reached
# (each leg compared from its own start) and one telemetry period (4 Hz) of lead or lag is
# allowed within a leg; the amplitude tolerances stay the defaults, and
# test_the_comparison_fails_when_a_gain_is_changed shows the comparison still catches a
# changed gain with the same allowances (roll 0.14 off against 0.10).
BOX_ALIGN = "each-reached"
BOX_TIME_TOL_S = 0.25
# The box's last item is RTL from its last corner, which is home: the copter climbs to RTL_ALT
# and then closes what is left between its position estimate and home, a GPS-noise-sized
# error, so that stretch's attitude is a noise sample. Stops 20 and 21's CI runs both failed
# there (t=39.74 s, 4 s after the last corner) and nowhere else: a 0.37 rad roll peak in the
# reference, 0.22 and 0.25 on CI; eight noise draws in process (the same flight armed 0 to
# 1.3 s later) gave peaks of 0.28 to 0.38 under the PID and 0.30 to 0.39 under the LQR. So
# every field is compared up to the last corner, and the RTL by where the copter flies, its
# speed and its events (RTL_FIELDS).
RTL_FIELDS = (
    "GLOBAL_POSITION_INT.lat",
    "GLOBAL_POSITION_INT.lon",
    "GLOBAL_POSITION_INT.relative_alt",
    "VFR_HUD.groundspeed",
    MISSION_EVENTS,
)


# The box references were recorded when the quadcopter stopped at every waypoint; it now flies
# through hold-0 waypoints as ArduCopter does (WP_PASS_THRU 1), so they are flown with the
# old behaviour's parameter (the box's waypoints all have hold 0: nothing in the file says stop)
STOP_AT_WAYPOINTS = "WP_PASS_THRU 0\n"


def stop_at_waypoints(tmp_path, extra: str = "") -> str:
    path = tmp_path / "stop.parm"
    path.write_text(STOP_AT_WAYPOINTS + extra)
    return str(path)


def reached_s(reference: str) -> dict[int, float]:
    """When a flight reached each mission item, in seconds after its first MISSION_ITEM_REACHED
    (the first-reached time base)."""
    log = load_tlog(reference)
    stamps = [(ts, m.seq) for ts, m in log.from_system(log.vehicle().sysid) if m.get_type() == "MISSION_ITEM_REACHED"]
    return {seq: (ts - stamps[0][0]) * 1e-6 for ts, seq in reversed(stamps)}


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_box_mission_matches_its_reference_flight(sitl, controller, tmp_path):
    v = sitl(seed=1, speedup=10, controller=controller, params=stop_at_waypoints(tmp_path))
    reference = os.path.join(DATA, f"quad_box_{controller}.tlog")
    fly(v, BOX)
    assert v.stop() == 0
    # aligned on each MISSION_ITEM_REACHED: before the first, the GCS's wall-clock pacing of
    # arm -> takeoff -> AUTO decides when things happen; after it the vehicle flies alone
    box = dict(align=BOX_ALIGN, time_tol_s=BOX_TIME_TOL_S)
    last_corner_s = None if rerecording() else reached_s(reference)[5]  # re-recording: no reference yet
    assert_matches_reference(v.tlog, reference, end_s=last_corner_s, **box)
    assert_matches_reference(v.tlog, reference, fields=RTL_FIELDS, **box)


def test_the_comparison_fails_when_a_gain_is_changed(sitl, tmp_path):
    if rerecording():
        pytest.skip("re-recording references")
    # a much softer horizontal loop
    v = sitl(seed=1, speedup=10, params=stop_at_waypoints(tmp_path, "PSC_VELXY_P 0.6\nPSC_POSXY_P 0.4\n"))
    fly(v, BOX)
    v.stop()
    reference = os.path.join(DATA, "quad_box_pid.tlog")
    with pytest.raises(AssertionError) as err:  # the box test's comparison, up to the last corner
        assert_matches_reference(
            v.tlog, reference, align=BOX_ALIGN, time_tol_s=BOX_TIME_TOL_S, end_s=reached_s(reference)[5]
        )
    msg = str(err.value)
    assert "at t=" in msg and "reference" in msg and "tolerance" in msg


def test_airship_profile_matches_its_reference_flight(sitl):
    """The altitude-profile mission (the seed's 0.5 m/s climb to 10 m, then waypoints at 20 m
    and 8 m), compared from the first item reached on: before it the GCS's wall-clock pacing
    of arm and AUTO decides where along the track the climb starts (arming shows in a 1 Hz
    HEARTBEAT, so aligning on arming jitters by up to a second). That start also shifts the
    along-track position by up to a second of flight (6 m/s), hence 8 m on latitude (the track
    runs north) and 0.15 rad on pitch (the climbs start up to a second apart); altitude, speed
    and the mission events keep the default tolerances."""
    v = sitl(plant="airship", seed=1, speedup=10)
    flies_as_its_reference(
        v,
        AIRSHIP_PROFILE,
        "airship_profile.tlog",
        timeout_s=60,
        start_s=0.0,
        tolerances={"GLOBAL_POSITION_INT.lat": 8.0, "ATTITUDE.pitch": 0.15},
    )


def test_b747_waypoints_match_their_reference_flight(sitl):
    """Two 5 km legs with a 60 degree turn in AUTO (aligned on the first waypoint reached);
    positions within 30 m, the scale of a 747's turn, attitude as the default."""
    v = sitl(plant="b747", seed=1, speedup=60)
    flies_as_its_reference(
        v,
        B747_LEGS,
        "b747_two_legs.tlog",
        timeout_s=60,
        tolerances={"GLOBAL_POSITION_INT.lat": 30.0, "GLOBAL_POSITION_INT.lon": 30.0},
    )
