"""Parameter table of the 747 flight stack. Design defaults are the seed's (seed 003 §5.2-5.6);
names follow ArduPlane where ArduPlane has the idea (ROLL_LIMIT_DEG, NAVL1_*, WP_RADIUS,
WP_LOITER_RAD, RLL_RATE_*, YAW_RATE_*), B7_ otherwise."""

from __future__ import annotations

from dataclasses import replace

from autopilot import geofence as gf
from autopilot.fence_rally import FENCE_RALLY_PARAMS
from autopilot.params import ParamSpec, int_spec, pid_specs

CTRL_PID, CTRL_LQR, CTRL_PP = 0, 1, 2


CTRL_DOC = "lateral law: 0 PID cascade, 1 LQR, 2 pole placement"


def ctrl_type_spec() -> ParamSpec:
    """CTRL_TYPE for the 747: LQR by default (the seed's conclusion, §6)."""
    return int_spec("CTRL_TYPE", CTRL_LQR, 0, 2, CTRL_DOC)


def plane_fence_rally_params() -> list[ParamSpec]:
    """The shared fence and rally table with ArduPlane's FENCE_ACTION numbers and its rally
    defaults (RALLY_LIMIT_KM 5, RALLY_INCL_HOME 0: ArduPlane's Parameters.cpp / AP_Rally)."""
    plane = {
        "FENCE_ACTION": gf.PLANE_FENCE_ACTION,
        "RALLY_LIMIT_KM": replace(_spec("RALLY_LIMIT_KM"), default=5.0),
        "RALLY_INCL_HOME": replace(_spec("RALLY_INCL_HOME"), default=0),
    }
    return [plane.get(s.name, s) for s in FENCE_RALLY_PARAMS]


def _spec(name: str) -> ParamSpec:
    return next(s for s in FENCE_RALLY_PARAMS if s.name == name)


def b747_specs() -> list[ParamSpec]:
    """The stack's own table (CTRL_TYPE comes with the identity parameters)."""
    S = ParamSpec
    return [
        int_spec("B7_OBSERVER", 1, 0, 1, "0 full state from the sensors, 1 observer on measured [v, r]"),
        # pole placement, seed §5.2 (MIL-F-8785C Class III, Cat. A, Level 1)
        S("B7_PP_ROLL", -0.8, -5.0, -0.05, "1/s", "roll-subsidence pole (seed -0.8)"),
        S("B7_PP_DR_WN", 0.5, 0.05, 3.0, "rad/s", "Dutch-roll natural frequency (seed 0.5)"),
        S("B7_PP_DR_ZETA", 0.7, 0.1, 0.95, "", "Dutch-roll damping ratio (seed 0.7)"),
        S("B7_PP_SPIRAL", -0.0346, -2.0, -0.005, "1/s", "spiral pole (seed -0.0346)"),
        S("B7_PP_OBS_MUL", 2.0, 1.0, 10.0, "", "observer poles = this times the controller's (seed 2)"),
        int_spec(
            "B7_PP_GAIN",
            0,
            0,
            1,
            "pole-placement gain: 0 python-control place on B7_PP_* poles, "
            "1 the seed's printed Eq.44 gain (places the seed's poles only)",
        ),
        # LQR, seed §5.3 Eq.46-47: Q = I4, R = 10 I2
        S("B7_LQR_QV", 1.0, 0.0, 1e4, "", "LQR state weight on v"),
        S("B7_LQR_QP", 1.0, 0.0, 1e4, "", "LQR state weight on p"),
        S("B7_LQR_QR", 1.0, 0.0, 1e4, "", "LQR state weight on r"),
        S("B7_LQR_QPHI", 1.0, 0.0, 1e4, "", "LQR state weight on phi"),
        S("B7_LQR_R", 10.0, 1e-3, 1e4, "", "LQR input weight on each surface"),
        # LQR-dual observer, seed §5.6 Eq.51-52: Qo = diag(30, 60, 1, 30), Po = 80 I2
        S("B7_OBS_QV", 30.0, 0.0, 1e4, "", "observer weight on v"),
        S("B7_OBS_QP", 60.0, 0.0, 1e4, "", "observer weight on p"),
        S("B7_OBS_QR", 1.0, 0.0, 1e4, "", "observer weight on r"),
        S("B7_OBS_QPHI", 30.0, 0.0, 1e4, "", "observer weight on phi"),
        S("B7_OBS_R", 80.0, 1e-3, 1e4, "", "observer measurement weight on v and r"),
        # turn-entry reference model for PP/LQR (ours, not the seed's; docs/b747.md)
        S("B7_REF_WN", 0.5, 0.0, 1.0, "rad/s", "PP/LQR bank reference filter frequency; 0 = steady-turn trim only"),
        S("B7_REF_PMAX", 5.0, 0.5, 10.0, "deg/s", "PP/LQR reference roll-rate limit"),
        S("B7_REF_ACC", 1.0, 0.05, 5.0, "deg/s/s", "PP/LQR reference roll-acceleration limit"),
        # outer loops
        S("ROLL_LIMIT_DEG", 25.0, 5.0, 35.0, "deg", "bank limit; sets the largest turn rate"),
        S("B7_HDG_GAIN", 0.15, 0.005, 1.0, "1/s", "heading hold, PID cascade: yaw-rate demand per rad of error"),
        S("B7_HDG_GAIN_SF", 0.045, 0.005, 1.0, "1/s", "heading hold, PP/LQR (slower inner loops): per rad of error"),
        S("NAVL1_PERIOD", 120.0, 10.0, 200.0, "s", "L1 period (ArduPlane 17 s; the 747's inner loops are slower)"),
        S("NAVL1_DAMPING", 0.75, 0.6, 1.0, "", "L1 damping"),
        S("WP_RADIUS", 1000.0, 100.0, 10000.0, "m", "a waypoint is reached inside this radius or past its finish line"),
        S("WP_LOITER_RAD", 4000.0, 2000.0, 20000.0, "m", "LOITER/RTL circle radius (positive: clockwise)"),
        # PID cascade (CTRL_TYPE 0), ArduPlane-like
        S("RLL2SRV_TCONST", 2.0, 0.4, 10.0, "s", "roll angle error -> roll-rate demand time constant"),
        S("RLL_RATE_MAX", 5.0, 1.0, 30.0, "deg/s", "roll-rate demand limit"),
        *pid_specs("RLL_RATE_", p=10.0, i=2.0, d=0.0, imax=0.2, ff=3.4, p_max=200.0, units="rad/(rad/s)"),
        *pid_specs("YAW_RATE_", p=8.0, i=1.0, d=0.0, imax=0.2, p_max=200.0, units="rad/(rad/s)"),
        S("YAW_SLIP_GAIN", 0.1, 0.0, 5.0, "rad/(m/s)", "rudder per m/s of lateral velocity (turn coordination)"),
    ]
