"""DORA's reference flight: a hover at 10 m through the seed's wind (4 m/s from 15 deg, turning
to 5 deg), flown by a GCS script that runs as a scheduler task, so every command lands on the
same simulated tick. Over UDP the same flight is too sensitive to when the GCS's commands
arrive (1 Hz GPS, weathervaning in wind: two UDP runs of one seed differed by 25 m), so the
reference is taken in simulated time and compared with the plugin's assert_matches_reference.

Re-record with:  ./run-tests tests/integration/test_dora_reference.py --mavsitl-rerecord"""

from __future__ import annotations

import os

from support import m, record_scripted_flight

from autopilot.sitl.pytest_plugin import assert_matches_reference
from autopilot.sitl.vehicles import vehicle_class

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFERENCE = os.path.join(ROOT, "tests", "data", "dora_hover.tlog")


def hover_flight(path: str, extra_params: dict | None = None) -> None:
    v = vehicle_class("dora")(seed=1, extra_params=extra_params)
    loiter = v.stack.role("LOITER")
    script = {
        2_000_000: m.MAVLink_command_long_message(1, 1, m.MAV_CMD_DO_SET_MODE, 0, 1, loiter, 0, 0, 0, 0, 0),
        2_500_000: m.MAVLink_command_long_message(1, 1, m.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
        3_000_000: m.MAVLink_command_long_message(1, 1, m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 10),
        3_500_000: m.MAVLink_param_set_message(1, 1, b"SIM_SEED_WIND", 1, m.MAV_PARAM_TYPE_INT8),
    }
    record_scripted_flight(v, path, script, 10, duration_s=60.0)


def test_dora_hover_matches_its_reference_flight(tmp_path):
    run = str(tmp_path / "hover.tlog")
    hover_flight(run)
    assert_matches_reference(run, REFERENCE, align="arm")


def test_the_dora_comparison_fails_when_the_lqr_weight_changes(tmp_path):
    from autopilot.sitl.pytest_plugin import rerecording

    if rerecording():
        return
    run = str(tmp_path / "hover.tlog")
    hover_flight(run, {"DLQ_Q_Y": 10.0})
    try:
        assert_matches_reference(run, REFERENCE, align="arm")
    except AssertionError as exc:
        assert "at t=" in str(exc) and "tolerance" in str(exc)
    else:
        raise AssertionError("a 100x softer cross-track weight still matched the reference")
