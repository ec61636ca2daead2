"""DORA's parameter table (names <= 16 characters, ArduPilot style where ArduPilot has one).

The DLQ_/DOBS_/DKF_ entries are the seed 001 design numbers (§3.2, §4; defaults explained in
docs/dora.md); changing one redesigns the gains at once (a failed design is refused and the old
gains kept)."""

from __future__ import annotations

from autopilot.fence_rally import FENCE_RALLY_PARAMS
from autopilot.params import ParamSpec, int_spec
from autopilot.stack import gcs_params, identity_params

DESIGN_PARAMS = [
    int_spec("EST_TYPE", 3, 1, 3, "observer: 1 pole placement, 2 Kalman, 3 both in series (seed §6)"),
    ParamSpec("DLQ_Q_X", 100.0, 0.0, 1e6, "", "LQR weight on along-heading error (seed start 100)"),
    ParamSpec("DLQ_Q_Y", 1000.0, 0.0, 1e6, "", "LQR weight on sideways error (seed start 100)"),
    ParamSpec("DLQ_Q_PSI", 0.0, 0.0, 1e6, "", "LQR weight on heading error"),
    ParamSpec("DLQ_Q_U", 0.0, 0.0, 1e6, "", "LQR weight on surge speed"),
    ParamSpec("DLQ_Q_V", 0.0, 0.0, 1e6, "", "LQR weight on sway speed"),
    ParamSpec("DLQ_Q_R", 0.0, 0.0, 1e6, "", "LQR weight on yaw rate"),
    ParamSpec("DLQ_R", 3.0, 1e-3, 1e6, "", "LQR weight on each thrust (seed start 1)"),
    ParamSpec("DLQ_AIRSPD", 3.0, 0.5, 8.0, "m/s", "design point: hover nose into a wind of this speed"),
    int_spec("DLQ_FF", 1, 0, 1, "1 cancel the estimated wind force with thrust"),
    ParamSpec("DOBS_POLE", 4.0, 0.05, 20.0, "rad/s", "pole-placement observer speed"),
    ParamSpec("DKF_Q_VEL", 1.0, 0.0, 1e3, "", "Kalman process noise on u and v (per s)"),
    ParamSpec("DKF_Q_YAWR", 0.1, 0.0, 1e3, "", "Kalman process noise on r (per s)"),
    ParamSpec("DKF_Q_DIST", 0.01, 0.0, 1e3, "", "Kalman process noise on the force states"),
    ParamSpec("DKF_R_GPS", 32.4, 0.01, 1e4, "m^2", "GPS variance per fix (5.69 m squared)"),
    ParamSpec("DKF_R_PSI", 0.01, 1e-6, 10.0, "rad^2", "compass variance (0.1 rad squared)"),
    ParamSpec("DKF_R_NU", 100.0, 1e-3, 1e6, "", "config 3: variance of observer 1's u, v, r"),
    ParamSpec("DWV_TAU", 10.0, 0.0, 600.0, "s", "hover heading follows the nose into the wind, 0 hold"),
]

NAV_PARAMS = [
    ParamSpec("WPNAV_SPEED", 200.0, 20.0, 700.0, "cm/s", "waypoint speed"),
    ParamSpec("WPNAV_RADIUS", 500.0, 100.0, 5000.0, "cm", "waypoint reached radius"),
    ParamSpec("RTL_ALT", 1000.0, 200.0, 10000.0, "cm", "return altitude above home"),
    ParamSpec("LAND_SPEED", 50.0, 10.0, 200.0, "cm/s", "descent speed in LAND"),
    ParamSpec("PILOT_THR_MAX", 100.0, 10.0, 100.0, "%", "MANUAL: stick to thrust at full deflection"),
    ParamSpec("DPID_POS_P", 0.3, 0.0, 5.0, "1/s", "PID cascade: surge speed per metre"),
    ParamSpec("DPID_SPD_P", 8.0, 0.0, 100.0, "N s/m", "PID cascade: speed P"),
    ParamSpec("DPID_SPD_I", 2.0, 0.0, 100.0, "N/m", "PID cascade: speed I"),
    ParamSpec("DPID_YAW_P", 1.0, 0.0, 10.0, "1/s", "PID cascade: heading P"),
    ParamSpec("DPID_RAT_P", 60.0, 0.0, 1000.0, "N m s", "PID cascade: yaw-rate P"),
    ParamSpec("DPID_RAT_I", 10.0, 0.0, 1000.0, "N m", "PID cascade: yaw-rate I"),
]

DORA_PARAMS = [
    *identity_params("control law: 0 cascaded PID, 1 LQR on the observer", 1),
    *gcs_params(10000),
    *DESIGN_PARAMS,
    *NAV_PARAMS,
    *FENCE_RALLY_PARAMS,  # last, so the older parameters keep their indexes
]
# the seed's flight is the LQR; CTRL_TYPE defaults to it here
DORA_PARAMS[2] = int_spec("CTRL_TYPE", 1, 0, 1, DORA_PARAMS[2].doc)
