"""Re-fly this project's reference flights over UDP and compare them with the recorded
tlogs in tests/data, through the pytest plugin (autopilot/sitl/pytest_plugin.py): one per
vehicle (quadcopter box mission under both laws, airship ramp, DORA hover, 747 waypoints).

Re-record with:  ./run-tests tests/e2e/test_reference_flights.py --mavsitl-rerecord"""

from __future__ import annotations

import os

import pytest

from autopilot.sitl.processes import module_argv, run_captured
from autopilot.sitl.pytest_plugin import assert_matches_reference, rerecording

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
# a 0.16 rad roll error (stop 19), and the shifts add up leg after leg: stop 20's CI had the
# roll 0.15 off 4 s after the last corner with a 0.25 s tube. So the box flights are
# re-aligned at every item reached (each leg compared from its own start) and one telemetry
# period (4 Hz) of lead or lag is allowed within a leg; the amplitude tolerances stay the
# defaults, and test_the_comparison_fails_when_a_gain_is_changed shows the comparison still
# catches a changed gain with the same allowances (roll 0.14 off against 0.10).
BOX_ALIGN = "each-reached"
BOX_TIME_TOL_S = 0.25


# The box references were recorded when the quadcopter stopped at every waypoint; it now flies
# through hold-0 waypoints as ArduCopter does (WP_PASS_THRU 1), so they are flown with the
# old behaviour's parameter (the box's waypoints all have hold 0: nothing in the file says stop)
STOP_AT_WAYPOINTS = "WP_PASS_THRU 0\n"


def stop_at_waypoints(tmp_path, extra: str = "") -> str:
    path = tmp_path / "stop.parm"
    path.write_text(STOP_AT_WAYPOINTS + extra)
    return str(path)


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_box_mission_matches_its_reference_flight(sitl, controller, tmp_path):
    v = sitl(seed=1, speedup=10, controller=controller, params=stop_at_waypoints(tmp_path))
    # aligned on each MISSION_ITEM_REACHED: before the first, the GCS's wall-clock pacing of
    # arm -> takeoff -> AUTO decides when things happen; after it the vehicle flies alone
    flies_as_its_reference(v, BOX, f"quad_box_{controller}.tlog", align=BOX_ALIGN, time_tol_s=BOX_TIME_TOL_S)


def test_the_comparison_fails_when_a_gain_is_changed(sitl, tmp_path):
    if rerecording():
        pytest.skip("re-recording references")
    # a much softer horizontal loop
    v = sitl(seed=1, speedup=10, params=stop_at_waypoints(tmp_path, "PSC_VELXY_P 0.6\nPSC_POSXY_P 0.4\n"))
    fly(v, BOX)
    v.stop()
    with pytest.raises(AssertionError) as err:
        assert_matches_reference(
            v.tlog, os.path.join(DATA, "quad_box_pid.tlog"), align=BOX_ALIGN, time_tol_s=BOX_TIME_TOL_S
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
