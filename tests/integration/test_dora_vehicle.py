"""The DORA vehicle in process (tests/support.Harness, plant "dora"): Blimp modes, refusals,
parameters that redesign the gains, LOITER hover in the seed's wind on the LQR."""

from __future__ import annotations

import math

import numpy as np
from support import Harness, m

from autopilot.frames import ned_to_geodetic
from autopilot.vehicles.dora import stack as ds
from autopilot.vehicles.dora.study import track_diameter


def airborne(h: Harness, alt: float = 10.0, **params) -> None:
    for k, v in params.items():
        h.v.params.set(k, v, save=False)
    h.wait_position()
    assert h.c.set_mode(ds.LOITER)[0] == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, alt).result == 0
    assert h.until(lambda: abs(h.v.x[6] - alt) < 0.5, 60), "never reached the hover height"


def test_loiter_holds_the_point_in_the_seeds_wind_with_the_lqr():
    h = Harness(plant="dora", seed=1)
    airborne(h, CTRL_TYPE=1, EST_TYPE=3)
    h.v.params.set("SIM_SEED_WIND", 1, save=False)
    xs, ys = [], []
    for _ in range(1200):  # 120 s of the seed's wind
        h.v.run_for(0.1)
        xs.append(h.v.x[0])
        ys.append(h.v.x[1])
    assert h.c.law == "lqr"
    assert h.c.mode.number == ds.LOITER
    d = track_diameter(xs, ys)
    print(f"LOITER in the seed wind, 120 s: track diameter {d:.1f} m")
    assert d < 10.0  # the seed's acceptance circle
    assert abs(h.v.x[6] - 10.0) < 0.5
    # the nose went into the wind (5 deg at the end of the timeline)
    assert abs(math.degrees(h.v.x[2]) - 5.0) < 10.0


def test_loiter_holds_heading_in_still_air_with_the_pid():
    h = Harness(plant="dora", seed=2)
    airborne(h, CTRL_TYPE=0)
    psi0 = h.v.x[2]
    worst = 0.0
    for _ in range(60):
        h.v.run_for(1.0)
        worst = max(worst, abs(math.degrees(h.v.x[2] - psi0)))
    assert worst < 10.0  # measured 2.5 deg
    assert math.hypot(h.v.x[0], h.v.x[1]) < 10.0


def test_loiter_holds_the_point_in_still_air_with_the_lqr():
    """The LQR's heading stiffness comes from the design wind's weathercock moment, so in still
    air its heading wanders (tens of degrees, docs/dora.md Limitations); the point is held."""
    h = Harness(plant="dora", seed=2)
    airborne(h, CTRL_TYPE=1)
    h.v.run_for(60.0)
    assert h.c.law == "lqr"
    assert math.hypot(h.v.x[0], h.v.x[1]) < 10.0


def test_position_target_in_loiter_moves_the_hold_point():
    h = Harness(plant="dora", seed=3)
    airborne(h)
    p = h.c.est.pos_ned_m
    o = h.c.est.origin
    lat, lon, _ = ned_to_geodetic(o[0], o[1], o[2], p[0] + 20.0, p[1], 0.0)
    h.send_global_target(lat, lon, 10.0)
    assert h.until(lambda: math.hypot(h.c.est.pos_ned_m[0] - p[0] - 20.0, h.c.est.pos_ned_m[1] - p[1]) < 5.0, 90)


def test_refusals_are_clear():
    h = Harness(plant="dora", seed=4)
    h.wait_position()
    res, text = h.c.set_mode(ds.AUTO)
    assert res == m.MAV_RESULT_FAILED and "needs a mission" in text
    res, text = h.c.set_mode(2)  # VELOCITY is not implemented
    assert res == m.MAV_RESULT_UNSUPPORTED and "Mode 2 not supported" in text
    res, text = h.c.guided_position(5.0, 0.0, -10.0)  # MANUAL takes no position target
    assert res == m.MAV_RESULT_FAILED and "LOITER" in text
    ack = h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0)
    assert ack.result == m.MAV_RESULT_FAILED
    assert any("not armed" in t for t in h.statustexts())
    assert h.c.mode.number == ds.MANUAL


def test_a_mission_item_beyond_the_gps_span_is_refused():
    h = Harness(plant="dora", seed=5)
    h.wait_position()
    h.run(0.5)
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_count_message(1, 1, 2, 0))
    h.run(0.2)
    home = m.MAVLink_mission_item_int_message(1, 1, 0, 0, 16, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0)
    lat, lon, _ = ned_to_geodetic(-35.363262, 149.165237, 584.0, 2000.0, 0.0, 0.0)
    far = m.MAVLink_mission_item_int_message(1, 1, 1, 3, 19, 0, 1, 10, 0, 0, 0, int(lat * 1e7), int(lon * 1e7), 10, 0)
    h.gcs.send(home)
    h.run(0.2)
    h.gcs.send(far)
    h.run(0.3)
    acks = h.gcs.of_type("MISSION_ACK")
    assert acks and acks[-1].type == m.MAV_MISSION_INVALID_PARAM5_X
    assert any("GPS span" in t for t in h.statustexts())


def test_design_parameters_redesign_the_gains_and_bad_ones_are_refused():
    h = Harness(plant="dora", seed=6)
    h.run(1.0)
    K0 = h.c.d.K.copy()
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"DLQ_R", 100.0, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.5)
    assert h.v.params["DLQ_R"] == 100.0
    assert np.max(np.abs(h.c.d.K)) < np.max(np.abs(K0))  # dearer thrust, smaller gains
    assert any("redesigned" in t for t in h.statustexts())
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"DOBS_POLE", -3.0, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.5)
    assert h.v.params["DOBS_POLE"] == 4.0  # out of range, old value kept
    vals = [p for p in h.gcs.of_type("PARAM_VALUE") if p.param_id == "DOBS_POLE"]
    assert vals and vals[-1].param_value == 4.0


def test_manual_flies_on_the_sticks():
    h = Harness(plant="dora", seed=7)
    h.wait_position()
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    for _ in range(30):
        h.gcs.send(m.MAVLink_rc_channels_override_message(1, 1, 1500, 1000, 1800, 1500, 0, 0, 0, 0))
        h.run(0.2)
    assert h.c.law == "manual"
    assert h.v.x[3] > 0.3 and h.v.x[6] > 0.5  # forward stick moves it on, throttle lifts it
