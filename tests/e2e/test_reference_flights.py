"""Re-fly this project's reference flights over UDP and compare them with the recorded
tlogs in tests/data, through the pytest plugin (autopilot/sitl/pytest_plugin.py).

Re-record with:  ./run-tests tests/e2e/test_reference_flights.py --mavsitl-rerecord"""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from autopilot.sitl.pytest_plugin import assert_matches_reference, rerecording

pytestmark = pytest.mark.e2e

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "tests", "data")
BOX = os.path.join(ROOT, "missions", "quad_box_30m.waypoints")


def fly(v, mission: str) -> None:
    res = subprocess.run([sys.executable, "-m", "gcs_tools", "fly-mission", mission, "--connect", v.connect_url,
                          "--timeout", "100"], cwd=ROOT, capture_output=True, text=True, timeout=130)
    assert res.returncode == 0, res.stdout + res.stderr


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_box_mission_matches_its_reference_flight(sitl, controller):
    v = sitl(seed=1, speedup=10, controller=controller)
    fly(v, BOX)
    assert v.stop() == 0
    # aligned on the first MISSION_ITEM_REACHED: before it, the GCS's wall-clock pacing of
    # arm -> takeoff -> AUTO decides when things happen; after it the vehicle flies alone
    assert_matches_reference(v.tlog, os.path.join(DATA, f"quad_box_{controller}.tlog"), align="first-reached")


def test_the_comparison_fails_when_a_gain_is_changed(sitl, tmp_path):
    if rerecording():
        pytest.skip("re-recording references")
    params = tmp_path / "soft.parm"
    params.write_text("PSC_VELXY_P 0.6\nPSC_POSXY_P 0.4\n")       # a much softer horizontal loop
    v = sitl(seed=1, speedup=10, params=str(params))
    fly(v, BOX)
    v.stop()
    with pytest.raises(AssertionError) as err:
        assert_matches_reference(v.tlog, os.path.join(DATA, "quad_box_pid.tlog"), align="first-reached")
    msg = str(err.value)
    assert "at t=" in msg and "reference" in msg and "tolerance" in msg
