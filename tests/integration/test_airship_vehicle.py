"""The airship as a MAVLink vehicle, in process over the in-memory link, in sim time: Blimp
modes and their refusals, LOITER altitude targets, the track in GLOBAL_POSITION_INT, mission
projection and refusals, the altitude-profile mission under both laws, gusts from SIM_
parameters, LAND, and bad input."""

from __future__ import annotations

import math
import os

import pytest
from support import Harness, m
from test_mavlink_services import MISSIONS, item, upload

from autopilot.frames import geodetic_to_ne, ned_to_geodetic
from autopilot.vehicles.airship import modes as am

HOME = (-35.363262, 149.165237, 584.0, 90.0)  # heading east: the track runs east
# what gcs_tools altitude-ramp sends: position and vz used, vx/vy, accelerations and yaw ignored
RAMP_MASK = (
    m.POSITION_TARGET_TYPEMASK_VX_IGNORE
    | m.POSITION_TARGET_TYPEMASK_VY_IGNORE
    | m.POSITION_TARGET_TYPEMASK_AX_IGNORE
    | m.POSITION_TARGET_TYPEMASK_AY_IGNORE
    | m.POSITION_TARGET_TYPEMASK_AZ_IGNORE
    | m.POSITION_TARGET_TYPEMASK_YAW_IGNORE
    | m.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
)


def _h(seed=7, ctrl=0, home=HOME, **params):
    return Harness(seed=seed, plant="airship", home=home, extra_params={"CTRL_TYPE": ctrl, **params})


def _airborne(h: Harness, alt: float = 10.0) -> None:
    h.wait_position()
    assert h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, am.LOITER).result == 0
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, alt).result == 0
    assert h.until(lambda: abs(h.v.x[5] - alt) < 0.3 and h.c.alt_ref.arrived, 60)
    h.run(10.0)


def _on_track(n_m, home=HOME):
    """A point n_m along the track of HOME."""
    c, s = math.cos(math.radians(home[3])), math.sin(math.radians(home[3]))
    lat, lon, _ = ned_to_geodetic(home[0], home[1], home[2], n_m * c, n_m * s, 0.0)
    return lat, lon


def test_boots_in_manual_as_a_blimp_and_names_its_modes_as_pymavlink():
    from pymavlink import mavutil

    h = _h()
    h.run(1.5)
    hb = h.gcs.of_type("HEARTBEAT")[-1]
    assert hb.type == m.MAV_TYPE_AIRSHIP and mavutil.mode_string_v10(hb) == "MANUAL"
    assert mavutil.mode_mapping_bynumber(m.MAV_TYPE_AIRSHIP) == {n: c.name for n, c in h.c.MODES.items()}


@pytest.mark.parametrize("mode,why", [(am.RTL, "cannot turn back"), (am.VELOCITY, "no lateral axes")])
def test_modes_it_cannot_fly_are_refused_with_the_reason(mode, why):
    h = _h()
    _airborne(h, 5.0)
    ack = h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, mode)
    assert ack.result == m.MAV_RESULT_FAILED
    assert any(why in t for t in h.statustexts())
    assert h.c.mode.number == am.LOITER and h.c.armed
    assert h.command(m.MAV_CMD_NAV_RETURN_TO_LAUNCH).result != m.MAV_RESULT_ACCEPTED


def test_loiter_flies_the_track_at_cruise_speed_and_global_position_follows_it():
    h = _h()
    _airborne(h, 10.0)
    h.gcs.clear()
    h.run(10.0)
    gpi = h.gcs.of_type("GLOBAL_POSITION_INT")
    first, last = gpi[0], gpi[-1]
    n, e = geodetic_to_ne(first.lat * 1e-7, first.lon * 1e-7, last.lat * 1e-7, last.lon * 1e-7)
    dt = (last.time_boot_ms - first.time_boot_ms) * 1e-3
    assert abs(n) < 0.5 and e / dt == pytest.approx(6.0, abs=0.2)  # east at the trim speed
    assert last.relative_alt * 1e-3 == pytest.approx(10.0, abs=0.3)
    assert last.vx == pytest.approx(0, abs=20) and last.vy == pytest.approx(600, abs=25)
    assert last.hdg == 9000
    att = h.gcs.of_type("ATTITUDE")[-1]
    assert att.roll == 0.0 and att.yaw == pytest.approx(math.pi / 2, abs=1e-6)
    assert att.pitch == pytest.approx(h.v.x[2], abs=math.radians(0.6))  # the estimate, not truth
    assert h.c.landed_state == m.MAV_LANDED_STATE_IN_AIR


@pytest.mark.parametrize("ctrl", [0, 1], ids=["pid", "lqr"])
def test_streamed_position_targets_ramp_the_altitude_in_loiter(ctrl):
    """What gcs_tools altitude-ramp sends: SET_POSITION_TARGET_GLOBAL_INT at 10 Hz, altitude
    plus a climb-rate feed-forward; the lat/lon part is ignored (documented). The raw stream
    (ASHIP_ALT_ACC 0); the shaped default is tested in test_airship_alt_shaping.py."""
    h = _h(ctrl=ctrl, ASHIP_ALT_ACC=0.0)
    _airborne(h, 5.0)
    lat, lon = _on_track(-500.0)  # far off the current position: ignored
    start = h.v.time_s
    for k in range(int(20 / 0.1)):
        alt = min(15.0, 5.0 + 0.5 * k * 0.1)
        h.send_global_target(
            lat, lon, alt, RAMP_MASK, vel_ned=(0, 0, -0.5 if alt < 15.0 else 0.0), time_ms=int(h.v.time_s * 1000)
        )
        h.run(0.1)
        assert abs(h.v.x[5] - alt) < 1.5
    assert h.v.time_s - start == pytest.approx(20.0, abs=0.05)
    h.run(40.0)
    assert h.v.x[5] == pytest.approx(15.0, abs=0.3)
    assert h.c.law == ("lqr" if ctrl else "pid")


def test_position_target_outside_loiter_or_out_of_range_is_refused():
    h = _h()
    _airborne(h, 5.0)
    home_d = h.c.home_ned()[2]
    assert h.c.guided_position(0.0, 0.0, home_d - 500.0)[0] == m.MAV_RESULT_DENIED  # > ASHIP_ALT_MAX
    assert h.c.guided_position(0.0, 0.0, home_d + 3.0)[0] == m.MAV_RESULT_DENIED  # below home
    assert h.c.guided_position(0.0, math.nan, home_d - 6.0)[0] == m.MAV_RESULT_DENIED
    h.c.set_mode(am.HOLD)
    res, text = h.c.guided_position(0.0, 0.0, home_d - 6.0)
    assert res == m.MAV_RESULT_DENIED and "LOITER" in text


def test_change_speed_retrims_and_out_of_range_is_refused():
    """Under the PID (integral on speed); the seed's LQR has no integrator and wanders a few
    tenths of m/s on the estimate's biases (docs/airship.md)."""
    h = _h(ctrl=0)
    _airborne(h, 8.0)
    assert h.command(m.MAV_CMD_DO_CHANGE_SPEED, 0, 12.0).result == m.MAV_RESULT_DENIED
    assert h.command(m.MAV_CMD_DO_CHANGE_SPEED, 0, 4.5).result == m.MAV_RESULT_ACCEPTED
    h.run(40.0)
    assert h.v.x[0] == pytest.approx(4.5, abs=0.1)
    assert h.v.x[5] == pytest.approx(8.0, abs=0.4)
    assert h.c.trim.thrust_n < 4.0  # re-trimmed at 4.5 m/s (less drag)


def _mission(h):
    from gcs_tools.waypoints import load_wpl

    ws = load_wpl(os.path.join(MISSIONS, "airship_altitude_profile.waypoints"))
    frames = {0: m.MAV_FRAME_GLOBAL_INT, 2: m.MAV_FRAME_MISSION, 3: m.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}
    return [item(w.seq, w.command, w.lat, w.lon, w.alt, w.param1, w.param2, frames[w.frame]) for w in ws]


@pytest.mark.parametrize("ctrl", [0], ids=["pid"])  # the LQR flies it in tests/e2e/test_airship_udp.py
def test_altitude_profile_mission_is_flown_and_lands(ctrl):
    home = (-35.363262, 149.165237, 584.0, 0.0)  # the mission file's track runs north
    h = _h(seed=11, ctrl=ctrl, home=home)
    h.wait_position()
    assert upload(h, _mission(h)).type == m.MAV_MISSION_ACCEPTED
    assert h.c.set_mode(am.LOITER)[0] == 0 and h.c.arm()[0] == 0
    h.run(2.0)
    assert h.command(m.MAV_CMD_DO_SET_MODE, m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, am.AUTO).result == 0
    h.gcs.clear()
    alt_at = {}
    targets = {2: (250.0, 10.0), 3: (500.0, 20.0), 5: (750.0, 8.0)}

    def watch():
        for seq, (n, _alt) in targets.items():
            if seq not in alt_at and h.v.x[4] >= n:
                alt_at[seq] = h.v.x[5]
        return not h.c.armed

    assert h.until(watch, 300.0)
    h.run(1.0)
    reached = [r.seq for r in h.gcs.of_type("MISSION_ITEM_REACHED")]
    assert reached == [1, 2, 3, 5, 6]
    for seq, (n, alt) in targets.items():
        assert alt_at[seq] == pytest.approx(alt, abs=1.5), f"item {seq}: {alt_at[seq]:.2f} m at {n} m"
    assert h.v.x[5] < 0.5 and h.c.mode.number == am.LAND
    assert 840.0 < h.v.x[4] < 1050.0  # the descent starts at the NAV_LAND item
    assert "Mission complete" in h.statustexts()
    assert h.gcs.of_type("MISSION_CURRENT")[-1].mission_state == m.MISSION_STATE_COMPLETE


def test_mission_with_a_waypoint_off_the_track_is_refused():
    h = _h(home=(-35.363262, 149.165237, 584.0, 0.0))
    h.wait_position()
    items = _mission(h)
    lat, lon, _ = ned_to_geodetic(-35.363262, 149.165237, 584.0, 300.0, 45.0, 0.0)  # 45 m east of the track
    items[3] = item(3, m.MAV_CMD_NAV_WAYPOINT, lat, lon, 20.0)
    ack = upload(h, items)
    assert ack.type == m.MAV_MISSION_INVALID_PARAM5_X
    assert any("off the track" in t for t in h.statustexts())
    assert len(h.c.mission_items) <= 1


def test_a_waypoint_near_the_track_is_projected_onto_it():
    h = _h(home=(-35.363262, 149.165237, 584.0, 0.0))
    h.wait_position()
    items = _mission(h)
    lat, lon, _ = ned_to_geodetic(-35.363262, 149.165237, 584.0, 500.0, 20.0, 0.0)  # 20 m off: kept
    items[3] = item(3, m.MAV_CMD_NAV_WAYPOINT, lat, lon, 20.0)
    assert upload(h, items).type == m.MAV_MISSION_ACCEPTED
    from autopilot.vehicles.airship.guidance import project

    it = project(h.c.mission_items[3], h.c.track, h.c.home_alt_msl())
    assert it.along_m == pytest.approx(500.0, abs=0.01) and it.alt_m == 20.0


@pytest.mark.parametrize("bad", ["behind", "jump", "rtl", "too_high"])
def test_mission_items_the_airship_cannot_fly_are_refused(bad):
    h = _h(home=(-35.363262, 149.165237, 584.0, 0.0))
    h.wait_position()
    items = _mission(h)
    if bad == "behind":
        lat, lon = _on_track(100.0, (-35.363262, 149.165237, 584.0, 0.0))
        items[3] = item(3, m.MAV_CMD_NAV_WAYPOINT, lat, lon, 20.0)
        want, text = m.MAV_MISSION_INVALID_PARAM5_X, "no turning"
    elif bad == "jump":
        items[4] = item(4, m.MAV_CMD_DO_JUMP, p1=2, p2=1, frame=m.MAV_FRAME_MISSION)
        want, text = m.MAV_MISSION_UNSUPPORTED, "needs a turn"
    elif bad == "rtl":
        items[6] = item(6, m.MAV_CMD_NAV_RETURN_TO_LAUNCH)
        want, text = m.MAV_MISSION_UNSUPPORTED, "needs a turn"
    else:
        items[3] = item(3, m.MAV_CMD_NAV_WAYPOINT, items[3].x * 1e-7, items[3].y * 1e-7, 500.0)
        want, text = m.MAV_MISSION_INVALID_PARAM7, "ASHIP_ALT_MAX"
    ack = upload(h, items)
    assert ack.type == want
    assert any(text in t for t in h.statustexts())


@pytest.mark.parametrize("axis,param", [("x", "SIM_GUST_X"), ("z", "SIM_GUST_Z")])
def test_a_gust_is_triggered_in_flight_from_sim_parameters(axis, param):
    h = _h(ctrl=1)
    _airborne(h, 10.0)
    for name, value in (
        (param, 2.0),
        ("SIM_GUST_X" if axis == "z" else "SIM_GUST_Z", 0.0),
        ("SIM_GUST_DUR", 5.0),
        ("SIM_GUST_START", 1),
    ):
        h.gcs.send(m.MAVLink_param_set_message(1, 1, name.encode(), value, m.MAV_PARAM_TYPE_REAL32))
    h.run(0.2)
    assert h.v.gust_active() and h.v.u[5:7] == ([2.0, 0.0] if axis == "x" else [0.0, 2.0])
    hs = []
    h.until(lambda: hs.append(h.v.x[5]) or not h.v.gust_active(), 10.0)
    assert 4.8 < len(hs) * 0.01 < 5.2  # lasted SIM_GUST_DUR (100 Hz physics)
    assert h.v.params["SIM_GUST_START"] == 0 and h.v.u[5:7] == [0.0, 0.0]
    h.until(lambda: hs.append(h.v.x[5]) and False, 60.0)
    dev = max(abs(x - 10.0) for x in hs)
    # a vertical gust moves it by metres (study, vehicle-gust-z LQR: 5.4 m), a head/tail one barely
    assert (dev > 3.0) if axis == "z" else (dev < 0.3)
    assert abs(hs[-1] - 10.0) < 0.3  # and it comes back
    vals = [p for p in h.gcs.of_type("PARAM_VALUE") if p.param_id == "SIM_GUST_START"]
    assert vals and vals[0].param_value == 1


def test_ctrl_type_switches_the_law_in_flight_and_ctrl_law_is_streamed():
    h = _h(ctrl=0)
    _airborne(h, 8.0)
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"CTRL_TYPE", 1, m.MAV_PARAM_TYPE_INT32))
    h.run(15.0)
    assert h.c.law == "lqr" and h.v.x[5] == pytest.approx(8.0, abs=0.4)
    laws = [x.value for x in h.gcs.of_type("NAMED_VALUE_INT") if x.name == "CTRL_LAW"]
    assert laws and laws[-1] == 1


def test_land_sinks_at_land_speed_and_disarms_low():
    h = _h()
    _airborne(h, 6.0)
    assert h.command(m.MAV_CMD_NAV_LAND).result == m.MAV_RESULT_ACCEPTED
    t0, h0 = h.v.time_s, h.v.x[5]
    assert h.until(lambda: not h.c.armed, 60.0)
    rate = (h0 - h.v.x[5]) / (h.v.time_s - t0)
    assert rate == pytest.approx(0.3, abs=0.06)
    assert h.v.x[5] < 0.4 and h.c.landed
    assert any("landed" in t for t in h.statustexts())


def test_hold_stops_the_motors_and_it_floats_on():
    h = _h()
    _airborne(h, 8.0)
    assert h.c.set_mode(am.HOLD)[0] == 0
    h.run(20.0)
    assert h.v.u[0] == 0.0 and h.v.x[0] < 4.0  # slowing down by drag
    assert abs(h.v.x[5] - 8.0) < 3.0  # neutral buoyancy: no fall


def test_out_of_range_and_nan_parameters_are_refused():
    h = _h()
    h.run(0.5)
    for name, value in ((b"ASHIP_SPEED", 25.0), (b"LQR_R_T", 0.0), (b"ALT_PID_P", float("nan"))):
        old = h.v.params[name.decode()]
        h.gcs.clear()
        h.gcs.send(m.MAVLink_param_set_message(1, 1, name, value, m.MAV_PARAM_TYPE_REAL32))
        h.run(0.3)
        vals = [p for p in h.gcs.of_type("PARAM_VALUE") if p.param_id == name.decode()]
        assert vals and vals[-1].param_value == pytest.approx(old)
        assert h.v.params[name.decode()] == old
        assert any(t.startswith(f"Param refused: {name.decode()}") for t in h.statustexts())


def test_param_names_fit_mavlink_and_are_unique():
    h = _h()
    names = h.v.params.names()
    assert len(names) == len(set(names)) and all(0 < len(n) <= 16 for n in names)


def test_gcs_heartbeat_loss_lands_the_airship_when_the_failsafe_is_on():
    h = _h(FS_GCS_ENABLE=5, FS_GCS_TIMEOUT=3)  # Blimp: 0 off or 5 LAND
    hb = m.MAVLink_heartbeat_message(m.MAV_TYPE_GCS, m.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3)
    h.gcs.send(hb)
    h.wait_position()
    assert h.c.set_mode(am.LOITER)[0] == 0 and h.c.arm()[0] == 0 and h.c.takeoff(6.0)[0] == 0
    for _ in range(40):  # a GCS alive for 40 s, then silent
        h.gcs.send(hb)
        h.run(1.0)
    assert h.c.mode.number == am.LOITER and h.v.x[5] > 5.5
    assert h.until(lambda: h.c.mode.number == am.LAND, 5.0)
    assert "GCS Failsafe: LAND" in h.statustexts()
    assert h.until(lambda: not h.c.armed, 60.0) and h.v.x[5] < 0.5


def test_can_mirror_carries_the_motors_and_the_vectoring_and_elevator_servos():
    import can as pycan

    from autopilot.can_mirror.buses import open_bus
    from autopilot.can_mirror.encoding import TransferDecoder

    h = _h()
    bus = open_bus("virtual:airship-can-test")
    mirror = h.v.attach_can(bus)
    listener = pycan.Bus(interface="virtual", channel="airship-can-test", receive_own_messages=False)
    try:
        _airborne(h, 5.0)
        dec = TransferDecoder()
        while listener.recv(timeout=0) is not None:
            pass
        h.run(1.0)
        got = []
        while (msg := listener.recv(timeout=0)) is not None:
            t = dec.feed(msg.arbitration_id, bytes(msg.data), extended=msg.is_extended_id, timestamp=msg.timestamp)
            if t is not None:
                got.append(t)
        raws = [t for t in got if t.short_type == "RawCommand"]
        arrays = [t for t in got if t.short_type == "ArrayCommand"]
        assert len(raws) >= 45 and len(arrays) >= 45  # 50 Hz each
        thrust, mu, de = h.v.cmd
        assert raws[-1].esc_thrust == pytest.approx([thrust / 12.0] * 2, abs=0.03)
        vals = [a[2] for a in arrays[-1].actuators]
        assert vals == pytest.approx([mu / 90.0, de / 25.0], abs=0.05)
    finally:
        listener.shutdown()
        mirror.close()


def test_vectoring_is_held_at_trim_unless_vec_mode_frees_it():
    h = _h()
    _airborne(h, 6.0)
    assert h.v.u[1] == pytest.approx(1.6221, abs=1e-3)
    h.v.params.set("VEC_MODE", 1)
    h.v.params.set("VEC_ANGLE", 10.0)
    h.run(1.0)  # 30 deg/s servo
    assert h.v.u[1] == pytest.approx(10.0, abs=1e-6)
    h.run(20.0)
    # the laws fly on; off its trim the seed's tiny Ki (1.1e-4) leaves an altitude offset (0.8 m)
    assert h.v.x[5] == pytest.approx(6.0, abs=1.5)


def test_lqr_preset_loads_the_codes_weights_and_redesigns():
    h = _h(ctrl=1)
    k_text = h.c.lqr.design.Kx.copy()
    h.gcs.send(m.MAVLink_param_set_message(1, 1, b"LQR_PRESET", 1, m.MAV_PARAM_TYPE_INT32))
    h.run(0.3)
    assert h.v.params["LQR_R_T"] == 0.01 and h.v.params["LQR_Q_H"] == 1000.0
    assert h.c.lqr.design.Kx[0, 5] > 2.5 * k_text[0, 5]  # code R: 272.6 vs 87.6 N/m at 50 Hz
