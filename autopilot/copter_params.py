"""Parameter table of the multicopter flight stack. Names, meanings and units follow
ArduCopter 4.x (cm, cm/s, centidegrees where ArduPilot uses them) so that a user's habits
and parameter files carry over; gains were tuned for the seed 002 airframe (docs/tuning)."""
from __future__ import annotations

from autopilot.params import ParamSpec, pid_specs

COPTER_PARAMS: list[ParamSpec] = [
    ParamSpec("SYSID_THISMAV", 1, 1, 255, "", "MAVLink system id of this vehicle", integer=True),
    ParamSpec("SYSID_MYGCS", 255, 1, 255, "", "system id of the ground station", integer=True),
    ParamSpec("CTRL_TYPE", 0, 0, 0, "", "0 cascaded PID (LQR arrives with issue 3)", integer=True),
    # rate loop: rad/s error -> normalised torque (1 = full differential thrust)
    *pid_specs("ATC_RAT_RLL_", 1.5, 0.5, 0.03, 0.5, fltt=20.0, fltd=20.0, p_max=10.0),
    *pid_specs("ATC_RAT_PIT_", 1.5, 0.5, 0.03, 0.5, fltt=20.0, fltd=20.0, p_max=10.0),
    *pid_specs("ATC_RAT_YAW_", 8.0, 1.0, 0.0, 0.5, fltt=20.0, flte=2.5, p_max=50.0),
    ParamSpec("ATC_ANG_RLL_P", 4.5, 0.0, 20.0, "1/s", "roll angle error to rate"),
    ParamSpec("ATC_ANG_PIT_P", 4.5, 0.0, 20.0, "1/s", "pitch angle error to rate"),
    ParamSpec("ATC_ANG_YAW_P", 2.0, 0.0, 20.0, "1/s", "yaw angle error to rate"),
    ParamSpec("ATC_ACCEL_R_MAX", 36000, 0, 180000, "cdeg/s/s", "roll acceleration limit, 0 off"),
    ParamSpec("ATC_ACCEL_P_MAX", 36000, 0, 180000, "cdeg/s/s", "pitch acceleration limit, 0 off"),
    ParamSpec("ATC_ACCEL_Y_MAX", 1000, 0, 72000, "cdeg/s/s", "yaw acceleration limit, 0 off"),
    ParamSpec("ATC_RATE_RP_MAX", 180, 0, 1080, "deg/s", "roll/pitch rate limit, 0 off"),
    ParamSpec("ATC_RATE_Y_MAX", 30, 0, 1080, "deg/s", "yaw rate limit, 0 off"),
    # position controller (ArduCopter 4.x cm-based semantics)
    ParamSpec("PSC_POSXY_P", 1.0, 0.0, 5.0, "1/s", "horizontal position error to velocity"),
    *pid_specs("PSC_VELXY_", 3.0, 1.0, 0.5, 1000.0, flte=5.0, fltd=5.0, p_max=10.0, imax_max=4000.0),
    ParamSpec("PSC_POSZ_P", 1.0, 0.0, 5.0, "1/s", "vertical position error to climb rate"),
    ParamSpec("PSC_VELZ_P", 5.0, 0.0, 20.0, "1/s", "climb-rate error to vertical acceleration"),
    *pid_specs("PSC_ACCZ_", 0.5, 1.0, 0.0, 800.0, flte=20.0, p_max=10.0, imax_max=1000.0),
    ParamSpec("PSC_ACC_XY_MAX", 500, 50, 2000, "cm/s/s", "horizontal acceleration limit"),
    ParamSpec("ANGLE_MAX", 3000, 1000, 8000, "cdeg", "maximum lean angle"),
    ParamSpec("MOT_THST_HOVER", 0.44, 0.125, 0.6875, "", "collective thrust to hover"),
    ParamSpec("MOT_SPIN_ARM", 0.10, 0.0, 0.2, "", "motor output when armed on the ground"),
    ParamSpec("MOT_SPIN_MIN", 0.15, 0.0, 0.3, "", "lowest motor output in flight"),
    # navigation
    ParamSpec("WPNAV_SPEED", 500, 20, 2000, "cm/s", "horizontal waypoint speed"),
    ParamSpec("WPNAV_RADIUS", 200, 5, 1000, "cm", "waypoint acceptance radius"),
    ParamSpec("WPNAV_SPEED_UP", 250, 10, 1000, "cm/s", "climb speed in auto modes"),
    ParamSpec("WPNAV_SPEED_DN", 150, 10, 500, "cm/s", "descent speed in auto modes"),
    ParamSpec("WPNAV_ACCEL", 250, 50, 500, "cm/s/s", "horizontal acceleration on waypoint legs"),
    ParamSpec("WPNAV_JERK", 5.0, 0.5, 20.0, "m/s/s/s", "jerk limit on waypoint legs"),
    ParamSpec("WP_YAW_BEHAVIOR", 0, 0, 1, "", "0 keep heading, 1 face next waypoint", integer=True),
    ParamSpec("LOIT_SPEED", 1250, 20, 3500, "cm/s", "loiter pilot speed at full stick"),
    ParamSpec("PILOT_SPEED_UP", 250, 50, 500, "cm/s", "pilot climb rate at full stick"),
    ParamSpec("PILOT_SPEED_DN", 0, 0, 500, "cm/s", "pilot descent rate, 0 = PILOT_SPEED_UP"),
    ParamSpec("RTL_ALT", 1500, 200, 300000, "cm", "return altitude"),
    ParamSpec("RTL_ALT_FINAL", 0, 0, 1000, "cm", "altitude to hold over home, 0 lands"),
    ParamSpec("RTL_LOIT_TIME", 5000, 0, 60000, "ms", "wait over home before descending"),
    ParamSpec("LAND_SPEED", 50, 30, 200, "cm/s", "final descent rate"),
    ParamSpec("LAND_SPEED_HIGH", 0, 0, 500, "cm/s", "descent rate above LAND_ALT_LOW, 0 = WPNAV_SPEED_DN"),
    ParamSpec("LAND_ALT_LOW", 1000, 100, 10000, "cm", "altitude where final descent starts"),
    ParamSpec("DISARM_DELAY", 10, 0, 127, "s", "auto-disarm when landed, 0 off", integer=True),
    ParamSpec("ARMING_CHECK", 1, 0, 1, "", "1 run pre-arm checks, 0 skip them", integer=True),
    ParamSpec("RC_OVERRIDE_TIME", 3.0, -1.0, 120.0, "s", "RC override timeout (sim s), -1 never"),
    ParamSpec("FS_GCS_ENABLE", 0, 0, 2, "", "GCS heartbeat loss: 0 off, 1 RTL, 2 LAND", integer=True),
    ParamSpec("FS_GCS_TIMEOUT", 5, 2, 120, "s", "GCS heartbeat timeout (wall s)"),
    ParamSpec("BATT_CAPACITY", 5000, 100, 100000, "mAh", "battery capacity"),
    ParamSpec("BATT_ARM_VOLT", 10.5, 0.0, 60.0, "V", "minimum voltage to arm"),
]
