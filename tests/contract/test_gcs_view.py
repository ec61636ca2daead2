"""What a ground station sees, decoded from the vehicle's own MAVLink output (in process,
simulated time, every vehicle): HEARTBEAT base_mode bits in each mode, disarmed and armed on
the ground and flying; SYS_STATUS sensor and controller bits; EXTENDED_SYS_STATE landed state.

The expected bits are ArduPilot's rules, written here from its sources (not from ours):
- Copter (ArduCopter/GCS_Mavlink.cpp base_mode): STABILIZE | MANUAL_INPUT | CUSTOM_MODE always,
  GUIDED_ENABLED in AUTO, RTL, LOITER, GUIDED, CIRCLE, POSHOLD, BRAKE, SMART_RTL, AVOID_ADSB,
  FOLLOW, AUTO_RTL; SAFETY_ARMED when armed.
- Plane (ArduPlane/GCS_Mavlink.cpp): CUSTOM_MODE; STABILIZE in every mode but INITIALISING
  (the training flags are clear outside TRAINING), MANUAL_INPUT with stick mixing on (default);
  GUIDED_ENABLED in AUTO, RTL, LOITER, GUIDED, CIRCLE, TAKEOFF, THERMAL, AVOID_ADSB, AUTOLAND.
- Blimp (Blimp/GCS_Mavlink.cpp): STABILIZE | MANUAL_INPUT | CUSTOM_MODE, never GUIDED_ENABLED.
- SYS_STATUS controllers (GCS_Copter.cpp / GCS_Plane.cpp update_vehicle_sensor_status_flags):
  Copter rate, attitude and yaw always, + altitude in ALT_HOLD, + altitude and XY in the
  position modes and LAND; Plane none in MANUAL, rate and attitude in FBWA/CRUISE, all five in
  AUTO/RTL/LOITER/GUIDED. Blimp's rule is not checked here (we give it Copter's)."""

from __future__ import annotations

import pytest
from pymavlink import mavutil
from support import Harness, m

CUSTOM, STAB, GUIDED = (
    m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    m.MAV_MODE_FLAG_STABILIZE_ENABLED,
    m.MAV_MODE_FLAG_GUIDED_ENABLED,
)
MANUAL_IN, ARMED = m.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED, m.MAV_MODE_FLAG_SAFETY_ARMED
RATE, ATT, YAW = (
    m.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL,
    m.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION,
    m.MAV_SYS_STATUS_SENSOR_YAW_POSITION,
)
Z, XY = m.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL, m.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
CONTROLLERS = RATE | ATT | YAW | Z | XY
GPS_BIT = m.MAV_SYS_STATUS_SENSOR_GPS

COPTER_GUIDED = {
    "AUTO",
    "RTL",
    "LOITER",
    "GUIDED",
    "CIRCLE",
    "POSHOLD",
    "BRAKE",
    "SMART_RTL",
    "AVOID_ADSB",
    "FOLLOW",
    "AUTO_RTL",
}
PLANE_GUIDED = {"AUTO", "RTL", "LOITER", "GUIDED", "CIRCLE", "TAKEOFF", "THERMAL", "AVOID_ADSB", "AUTOLAND"}
COPTER_CONTROLLERS = {"STABILIZE": RATE | ATT | YAW, "ALT_HOLD": RATE | ATT | YAW | Z}
PLANE_CONTROLLERS = {"MANUAL": 0, "FBWA": RATE | ATT, "CRUISE": RATE | ATT}

PLANTS = ("quadcopter", "airship", "dora", "b747")
GROUND_PLANTS = ("quadcopter", "airship", "dora")  # the 747 boots armed in the air


def expected_base_mode(mav_type: int, mode: str, armed: bool) -> int:
    bits = CUSTOM | STAB | MANUAL_IN
    if mav_type == m.MAV_TYPE_QUADROTOR and mode in COPTER_GUIDED:
        bits |= GUIDED
    if mav_type == m.MAV_TYPE_FIXED_WING and mode in PLANE_GUIDED:
        bits |= GUIDED
    return bits | (ARMED if armed else 0)


def expected_controllers(mav_type: int, mode: str) -> int | None:
    if mav_type == m.MAV_TYPE_QUADROTOR:
        return COPTER_CONTROLLERS.get(mode, CONTROLLERS)
    if mav_type == m.MAV_TYPE_FIXED_WING:
        return PLANE_CONTROLLERS.get(mode, CONTROLLERS)
    return None


def last(h: Harness, kind: str, seconds: float = 1.1):
    """Run `seconds` with a cleared inbox and return the last `kind` message the GCS got."""
    h.gcs.clear()
    h.run(seconds)
    got = h.gcs.of_type(kind)
    assert got, f"no {kind} in {seconds} s"
    return got[-1]


def set_mode(h: Harness, number: int) -> bool:
    return h.command(m.MAV_CMD_DO_SET_MODE, CUSTOM, number).result == m.MAV_RESULT_ACCEPTED


def arm(h: Harness) -> None:
    assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == m.MAV_RESULT_ACCEPTED


def ground_armed(h: Harness, plant: str) -> None:
    h.wait_position()
    assert set_mode(h, h.c.ROLES.get("hold", 5) if plant == "quadcopter" else loiter_number(h))
    arm(h)


def loiter_number(h: Harness) -> int:
    return next(n for n, cls in h.c.MODES.items() if cls.name == "LOITER")


def airborne(h: Harness, plant: str) -> None:
    if plant == "b747":
        h.run(1.0)
        return
    if plant == "quadcopter":
        h.takeoff(10.0)
        return
    h.wait_position()
    assert set_mode(h, loiter_number(h))
    arm(h)
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0).result == 0
    assert h.until(lambda: h.c.alt_above_home_m() > 9.0, 90), "never climbed"
    h.run(3.0)


def check_heartbeat(h: Harness, armed: bool) -> str:
    hb = last(h, "HEARTBEAT")
    name = mavutil.mode_string_v10(hb)
    assert hb.custom_mode == h.c.mode.number
    want = expected_base_mode(hb.type, name, armed)
    assert hb.base_mode == want, (
        f"{name} armed={armed}: base_mode {hb.base_mode:#010b}, ArduPilot's rule gives {want:#010b}"
    )
    return name


def check_sys_status(h: Harness, mav_type: int, name: str) -> None:
    s = last(h, "SYS_STATUS", 0.6)
    present, enabled, health = (
        s.onboard_control_sensors_present,
        s.onboard_control_sensors_enabled,
        s.onboard_control_sensors_health,
    )
    assert present & CONTROLLERS == CONTROLLERS
    # ArduPilot reports a present but disabled fence as healthy (AC_Fence::sys_status_failed is
    # false while the fence is off), so GEOFENCE may stand in health without enabled
    assert enabled & ~present == 0 and health & ~enabled & ~m.MAV_SYS_STATUS_GEOFENCE == 0
    want = expected_controllers(mav_type, name)
    if want is not None:
        assert enabled & CONTROLLERS == want, f"{name}: controllers {enabled & CONTROLLERS:#x}, want {want:#x}"
    elif h.c.mode.needs_position:
        assert enabled & (XY | Z) == XY | Z


def modes_in_order(h: Harness) -> list[int]:
    """Every mode, the ones that end a flight (RTL, LAND) last."""
    late = {"RTL": 1, "LAND": 2}
    return sorted(h.c.MODES, key=lambda n: (late.get(h.c.MODES[n].name, 0), n))


@pytest.mark.parametrize("plant", GROUND_PLANTS)
def test_base_mode_disarmed_on_the_ground_in_every_mode(plant):
    h = Harness(plant=plant)
    h.wait_position()
    seen = []
    for number in modes_in_order(h):
        if not set_mode(h, number):
            continue
        seen.append(check_heartbeat(h, armed=False))
        assert last(h, "EXTENDED_SYS_STATE", 0.6).landed_state == m.MAV_LANDED_STATE_ON_GROUND
    assert len(seen) >= 3, seen


@pytest.mark.parametrize("plant", GROUND_PLANTS)
def test_armed_on_the_ground_is_reported_armed_and_landed(plant):
    h = Harness(plant=plant)
    ground_armed(h, plant)
    # first report after arming: still on the ground (the airship, armed in LOITER, starts
    # flying its track at once and is off the ground within a second or two)
    assert last(h, "EXTENDED_SYS_STATE", 0.6).landed_state == m.MAV_LANDED_STATE_ON_GROUND
    hb = last(h, "HEARTBEAT")
    assert hb.base_mode & ARMED, "armed on the ground, HEARTBEAT says disarmed"
    check_heartbeat(h, armed=True)
    if plant != "airship":
        assert hb.system_status == m.MAV_STATE_STANDBY
        assert last(h, "EXTENDED_SYS_STATE", 0.6).landed_state == m.MAV_LANDED_STATE_ON_GROUND
        # disarmed again: the bit goes
        assert h.command(m.MAV_CMD_COMPONENT_ARM_DISARM, 0).result == m.MAV_RESULT_ACCEPTED
        assert not last(h, "HEARTBEAT").base_mode & ARMED


@pytest.mark.parametrize("plant", PLANTS)
def test_base_mode_sys_status_and_landed_state_flying_in_every_mode(plant):
    h = Harness(plant=plant)
    airborne(h, plant)
    mav_type = h.v.MAV_TYPE
    seen = []
    for number in modes_in_order(h):
        if h.c.mode.number != number and not set_mode(h, number):
            continue
        name = h.c.MODES[number].name
        if name == "LAND":
            h.run(0.5)
            assert last(h, "EXTENDED_SYS_STATE", 0.6).landed_state in (
                m.MAV_LANDED_STATE_LANDING,
                m.MAV_LANDED_STATE_IN_AIR,
            )
        else:
            assert last(h, "EXTENDED_SYS_STATE", 0.6).landed_state == m.MAV_LANDED_STATE_IN_AIR
        seen.append(check_heartbeat(h, armed=True))
        check_sys_status(h, mav_type, name)
        assert last(h, "HEARTBEAT").system_status in (m.MAV_STATE_ACTIVE, m.MAV_STATE_CRITICAL)
    assert len(seen) >= 3, seen  # pilot modes without RC and AUTO without a mission refuse


def test_copter_landing_and_takeoff_states_are_reported():
    h = Harness(plant="quadcopter")
    h.wait_position()
    assert set_mode(h, 4)  # GUIDED
    arm(h)
    assert h.command(m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0).result == 0
    assert last(h, "EXTENDED_SYS_STATE", 1.0).landed_state == m.MAV_LANDED_STATE_TAKEOFF
    assert h.until(lambda: h.c.alt_above_home_m() > 9.7 and h.c.landed_state == 2, 40)
    assert last(h, "EXTENDED_SYS_STATE", 0.6).landed_state == m.MAV_LANDED_STATE_IN_AIR
    assert set_mode(h, 9)  # LAND
    assert last(h, "EXTENDED_SYS_STATE", 1.0).landed_state == m.MAV_LANDED_STATE_LANDING
    assert h.until(lambda: h.c.landed, 60)
    assert last(h, "EXTENDED_SYS_STATE", 3.0).landed_state == m.MAV_LANDED_STATE_ON_GROUND


@pytest.mark.parametrize("plant", PLANTS)
def test_gps_health_bit_follows_the_fix(plant):
    h = Harness(plant=plant)
    h.run(0.05)
    first = h.gcs.of_type("SYS_STATUS")
    if first and h.v.stack.last_gps is None:
        assert not first[0].onboard_control_sensors_health & GPS_BIT
    h.wait_position()
    s = last(h, "SYS_STATUS", 0.6)
    assert s.onboard_control_sensors_health & GPS_BIT
    assert s.onboard_control_sensors_present & GPS_BIT and s.onboard_control_sensors_enabled & GPS_BIT
