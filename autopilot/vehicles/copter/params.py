"""Parameter table of the multicopter flight stack. Names, meanings and units follow
ArduCopter 4.x (cm, cm/s, centidegrees where ArduPilot uses them) so that a user's habits
and parameter files carry over; gains were tuned for the seed 002 airframe (docs/tuning)."""

from __future__ import annotations

from autopilot.fence_rally import FENCE_RALLY_PARAMS
from autopilot.params import ParamSpec, int_spec, pid_specs
from autopilot.stack import gcs_params, identity_params

COPTER_PARAMS: list[ParamSpec] = [
    *identity_params("control law: 0 cascaded PID, 1 LQR, 2 seed 002 SFB-Fuzzy", ctrl_max=2),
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
    int_spec(
        "WP_PASS_THRU",
        1,
        0,
        1,
        "1 fly through hold-0 waypoints into the next (ArduCopter), 0 stop at each (reference flights)",
    ),
    int_spec("WP_YAW_BEHAVIOR", 0, 0, 1, "0 keep heading, 1 face next waypoint"),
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
    *gcs_params(),
    ParamSpec("BATT_ARM_VOLT", 10.5, 0.0, 60.0, "V", "minimum voltage to arm"),
]

# -- LQR weights (diagonals of Q and R, see autopilot/control/lqr_flight.py) -----------------
from autopilot.control.lqr_flight import DEFAULT_Q, DEFAULT_R  # noqa: E402

LQR_Q_NAMES = [
    "LQR_Q_N",
    "LQR_Q_E",
    "LQR_Q_D",
    "LQR_Q_VN",
    "LQR_Q_VE",
    "LQR_Q_VD",
    "LQR_Q_RLL",
    "LQR_Q_PIT",
    "LQR_Q_YAW",
    "LQR_Q_P",
    "LQR_Q_Q",
    "LQR_Q_R",
    "LQR_Q_IN",
    "LQR_Q_IE",
    "LQR_Q_ID",
]
LQR_R_NAMES = ["LQR_R_M1", "LQR_R_M2", "LQR_R_M3", "LQR_R_M4"]

# Seed 002 Q/R sets (digest §4.4), mapped to this controller. The seed's states are
# [phi, phi', theta, theta', psi, psi', x, x', y, y', z, z'] with motor speeds (rad/s) as inputs;
# here the inputs are thrust fractions, so R_here = R_seed / (dcmd/dw)^2 with
# dcmd/dw = 2 w_eq / w_max^2 = 5.081e-4 at hover (factor 3.874e6). The seed has no integrators;
# ours keep the default integrator weights. "manual" reads the seed's 13-entry Q_d as reading
# (b) of the digest: attitude 1, positions 1000, velocities 10.
_DCMD_DW = 2 * 1717.2868 / 2600.0**2
_I = list(DEFAULT_Q[12:15])


def _seed_q(phi, dphi, th, dth, psi, dpsi, x, dx, y, dy, z, dz):
    return [x, y, z, dx, dy, dz, phi, th, psi, dphi, dth, dpsi, *_I]


LQR_PRESETS = {
    1: (_seed_q(1, 1, 1, 1, 1, 1, 1000, 10, 1000, 10, 1000, 10), [1e-4 / _DCMD_DW**2] * 4),
    2: (
        _seed_q(2624.34, 11.31, 51.96, 293.19, 4719.87, 7194.45, 9917.41, 1.03, 9917.41, 1.03, 9917.41, 1.03),
        [128.27 / _DCMD_DW**2] * 4,
    ),
    3: (
        _seed_q(627.40, 1.08, 8321.00, 1.06, 193.03, 6234.51, 6185.14, 266.1255, 6185.14, 266.1255, 6185.14, 266.1255),
        [6.10e-5 / _DCMD_DW**2] * 4,
    ),
}

COPTER_PARAMS += [
    *(ParamSpec(n, q, 0.0, 1e6, "", "LQR state weight") for n, q in zip(LQR_Q_NAMES, DEFAULT_Q)),
    *(ParamSpec(n, r, 1e-6, 1e10, "", "LQR input weight") for n, r in zip(LQR_R_NAMES, DEFAULT_R)),
    int_spec("LQR_PRESET", 0, 0, 3, "load Q/R: 1 seed manual, 2 seed GA(1), 3 seed GA(2)"),
    # mission commands, fence, rally (appended so that the indices above stay where they were)
    ParamSpec("CIRCLE_RADIUS", 1000, 0, 200000, "cm", "NAV_LOITER_TURNS radius when the item gives 0"),
    ParamSpec("CIRCLE_RATE", 20, -90, 90, "deg/s", "NAV_LOITER_TURNS angular rate limit"),
    *FENCE_RALLY_PARAMS,
    int_spec("FS_CRASH_CHECK", 1, 0, 1, "crash check: 0 off, 1 disarm after 2 s beyond 30 deg of the wanted lean"),
]
