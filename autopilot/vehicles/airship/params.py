"""The airship's parameter table (ArduPilot-style names, declaration order = param index).
Gains cite the seed (../shared/seeds/000_1a7fbaee8c091dd3.txt); the rest are our choices,
written beside each value."""

from __future__ import annotations

from autopilot.fence_rally import FENCE_RALLY_PARAMS
from autopilot.params import ParamSpec, int_spec, pid_specs

# seed §3.2.1 (L542-556), digest §6.1: altitude -> elevator PID in rad of elevator per metre
ALT_PID = pid_specs("ALT_PID_", 0.1752, 0.0001113, 0.6897, 0.35, p_max=10.0, imax_max=0.5, units="rad/m")
# seed §3.2.1: speed -> thrust PI in N per motor per m/s
SPD_PID = pid_specs("SPD_PID_", 1.9943, 0.82755, 0.0, 8.0, p_max=50.0, imax_max=12.0, units="N/(m/s)")

# seed §3.2.2 (L558-572) and App. C: Q over [u, w, theta, q, x_e, h], R over [T, de]
LQR_Q_NAMES = ("LQR_Q_U", "LQR_Q_W", "LQR_Q_THETA", "LQR_Q_Q", "LQR_Q_XE", "LQR_Q_H")
LQR_R_NAMES = ("LQR_R_T", "LQR_R_DE")
LQR_PRESETS = {
    0: ((1.0, 1.0, 10.0, 10.0, 1.0, 1000.0), (0.1, 10.0)),  # the text, §3.2.2
    1: ((1.0, 1.0, 10.0, 10.0, 1.0, 1000.0), (0.01, 10.0)),
}  # the code, App. C
_Q, _R = LQR_PRESETS[0]

AIRSHIP_PARAMS = [
    *ALT_PID,
    *SPD_PID,
    *(
        ParamSpec(n, q, 0.0, 1e6, "", f"LQR state weight on {n[6:].lower()} (seed §3.2.2)")
        for n, q in zip(LQR_Q_NAMES, _Q)
    ),
    ParamSpec(LQR_R_NAMES[0], _R[0], 1e-4, 1e4, "1/N^2", "LQR weight on thrust per motor (text 0.1, code 0.01)"),
    ParamSpec(LQR_R_NAMES[1], _R[1], 1e-4, 1e4, "1/deg^2", "LQR weight on the elevator (seed 10)"),
    int_spec("LQR_XE_MODE", 1, 0, 1, "LQR x_e: 1 keep station with a point at cruise speed (seed reading), 0 none"),
    ParamSpec("LQR_XE_MAX", 20.0, 1.0, 1000.0, "m", "largest along-track station error the LQR sees (ours)"),
    int_spec("LQR_PRESET", 0, 0, 1, "write to load weights: 0 seed text R=0.1, 1 seed code R=0.01"),
    ParamSpec("ASHIP_SPEED", 6.0, 3.0, 9.0, "m/s", "cruise speed along body X (seed trim V = 6)"),
    ParamSpec("ASHIP_CLIMB", 0.5, 0.1, 2.0, "m/s", "climb/sink rate of AUTO legs and TAKEOFF (seed gentle ramp 0.5)"),
    ParamSpec("ASHIP_CLIMB_MAX", 1.0, 0.1, 3.0, "m/s", "fastest LOITER altitude-target change (seed steep ramp 1)"),
    ParamSpec(
        "ASHIP_ALT_ACC",
        1.0,
        0.0,
        5.0,
        "m/s/s",
        "LOITER streamed altitude targets: acceleration limit of the shaped reference "
        "(it brakes at half of it; 0: the raw stream, as the seed's ramps)",
    ),
    ParamSpec("ASHIP_ALT_JERK", 1.0, 0.01, 20.0, "m/s/s/s", "LOITER streamed altitude targets: jerk limit"),
    ParamSpec(
        "ASHIP_ALT_FF",
        0.5,
        0.0,
        1.0,
        "",
        "LOITER streamed altitude targets: share of the shaped velocity fed forward to the PID's D term",
    ),
    ParamSpec(
        "ASHIP_ALT_LEASH",
        5.0,
        0.05,
        100.0,
        "m",
        "LOITER streamed altitude targets: the shaped reference stays within this of the airship",
    ),
    ParamSpec("ASHIP_ALT_MAX", 120.0, 5.0, 1000.0, "m", "highest altitude target above home accepted"),
    ParamSpec("ASHIP_THR_MAX", 12.0, 1.0, 12.0, "N", "thrust per motor the laws may ask (plant limit 12 N)"),
    ParamSpec("ASHIP_ELEV_MAX", 25.0, 1.0, 25.0, "deg", "elevator travel the laws may ask (plant 25 deg)"),
    int_spec("VEC_MODE", 0, 0, 1, "vectoring: 0 held at trim (seed), 1 held at VEC_ANGLE"),
    ParamSpec("VEC_ANGLE", 1.6221, -90.0, 90.0, "deg", "vectoring angle when VEC_MODE = 1"),
    ParamSpec("WP_XTRACK_MAX", 30.0, 0.0, 1000.0, "m", "waypoints farther off the track are refused"),
    ParamSpec("WP_RADIUS", 2.0, 0.0, 100.0, "m", "along-track distance at which a waypoint counts as reached"),
    ParamSpec("LAND_SPEED", 0.3, 0.05, 1.0, "m/s", "LAND sink rate"),
    ParamSpec("LAND_ALT_LOW", 0.3, 0.0, 5.0, "m", "below this LAND cuts thrust and disarms when stopped"),
    *FENCE_RALLY_PARAMS,  # the older parameters keep their indexes: new ones after this
    int_spec(
        "LQR_REF_FF",
        1,
        0,
        1,
        "LQR on a shaped LOITER altitude target: 1 reference feed-forward from the seed's linear "
        "model, x_e anti-windup, jerk within the thrust's pitch authority; 0 the seed's level reference",
    ),
]
