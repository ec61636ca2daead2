"""The multicopter's 400 Hz inner loop compiled by numba: the vertical velocity and
acceleration loop (PositionController.update_z_vel), the attitude loop
(AttitudeController.angle_to_rate), the three rate PIDs (rate_to_torque, AC_PID as
autopilot.control.pid.Pid), the mixer (Mixer.mix) and the spin-min clamp, in one call. Every
line does the IEEE operations of the Python code it stands for, in the same order (no
fast-math; Python's two-argument min and max written out as the comparisons they make), so
the results are the same bits: autopilot/control/cascade.py checks that on random cases
before it swaps the kernel in. The state lives in one float64 array (layout below), which
the Python objects read and write through properties once swapped (cascade.py). Imports
numba: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from autopilot.control import attitude, pid
from autopilot.mixer import ROLL_PITCH_SCALE, YAW_SCALE

# the state array: four PIDs (vertical acceleration, roll, pitch, yaw rate) of PID_N slots
PID_N = 8  # integrator, target, error, derivative, p_term, d_term, reset_filter, nan_rejects
LIMITS = 32  # mixer limits: roll_pitch, yaw, throttle_lower, throttle_upper (1.0 / 0.0)
MIX_NAN = 36  # the mixer's nan_rejects
LAST_THR = 37  # the mixer's last good throttle
RATE_T = 38  # the attitude loop's rate targets (3)
ACCEL_T = 41  # the vertical loop's acceleration target (down)
OUT = 48  # the motor outputs (one per rotor)
# the gains array: the four PIDs' gains (p, i, d, ff, imax, fltt, flte, fltd), then
ANG_P = 32  # angle P (3), the acceleration limits (3) and rate limits (3) of AttitudeGains
VEL_Z_P = 41  # then vel_z_p, accel_z_max, hover_throttle of PositionGains
GAINS_N = 44


# the Python functions themselves, compiled
lowpass_alpha = njit(cache=True)(pid.lowpass_alpha)
sqrt_controller = njit(cache=True)(attitude.sqrt_controller)


@njit(cache=True)
def pid_update(st, gn, j, target, measurement, dt_s, limit):
    """Pid.update of PID j."""
    b = PID_N * j
    if not (math.isfinite(target) and math.isfinite(measurement)) or dt_s <= 0.0:
        st[b + 7] += 1.0
        return 0.0
    if st[b + 6] != 0.0:
        st[b + 6] = 0.0
        st[b + 1] = target
        st[b + 2] = target - measurement
        st[b + 3] = 0.0
    else:
        at = lowpass_alpha(gn[b + 5], dt_s)
        ae = lowpass_alpha(gn[b + 6], dt_s)
        ad = lowpass_alpha(gn[b + 7], dt_s)
        st[b + 1] += at * (target - st[b + 1])
        prev = st[b + 2]
        st[b + 2] += ae * ((st[b + 1] - measurement) - st[b + 2])
        d = (st[b + 2] - prev) / dt_s
        st[b + 3] += ad * (d - st[b + 3])
    e = st[b + 2]
    gi, imax = gn[b + 1], gn[b + 4]
    if gi != 0.0:
        integ = st[b]
        if not limit or (integ > 0.0 and e < 0.0) or (integ < 0.0 and e > 0.0):
            integ += gi * e * dt_s
            if integ > imax:
                integ = imax
            elif integ < -imax:
                integ = -imax
            st[b] = integ
    else:
        st[b] = 0.0
    st[b + 4] = gn[b] * e
    st[b + 5] = gn[b + 2] * st[b + 3]
    return st[b + 4] + st[b] + st[b + 5]


@njit(cache=True)
def clamp_rate(r, lim):
    """max(-lim, min(lim, r)) where lim > 0."""
    if lim > 0.0:
        r = r if r < lim else lim
        r = r if r > -lim else -lim
    return r


@njit(cache=True)
def span(v):
    """max(v), min(v) as Python's builtins find them (the first of equal values)."""
    hi = lo = v[0]
    for i in range(1, v.shape[0]):
        if v[i] > hi:
            hi = v[i]
        if v[i] < lo:
            lo = v[i]
    return hi, lo


@njit(cache=True)
def mix(st, fac, throttle, roll, pitch, yaw):
    """Mixer.mix into st[OUT:] (before the spin-min clamp), limits into st[LIMITS:]."""
    if not (math.isfinite(throttle) and math.isfinite(roll) and math.isfinite(pitch) and math.isfinite(yaw)):
        st[MIX_NAN] += 1.0
        throttle = st[LAST_THR]
        roll = pitch = yaw = 0.0
    st[LAST_THR] = throttle
    l_rp = l_yaw = l_lo = l_up = False
    thr = throttle
    if thr < 0.0:
        thr, l_lo = 0.0, True
    elif thr > 1.0:
        thr, l_up = 1.0, True
    r, p = ROLL_PITCH_SCALE * roll, ROLL_PITCH_SCALE * pitch
    n = fac.shape[1]
    rp = np.empty(n)
    for i in range(n):
        rp[i] = r * fac[0, i] + p * fac[1, i]
    hi, lo = span(rp)
    s = hi - lo
    if s > 1.0:
        k = 1.0 / s
        for i in range(n):
            rp[i] = rp[i] * k
        l_rp = True
        s = 1.0
    yaw_room = 0.5 * (1.0 - s)
    y = YAW_SCALE * yaw
    if abs(y) > yaw_room:
        y = yaw_room if y > 0 else -yaw_room
        l_yaw = True
    for i in range(n):
        rp[i] = rp[i] + y * fac[2, i]
    hi, lo = span(rp)
    t = thr
    if t + hi > 1.0:
        t = 1.0 - hi
        l_up = True
    if t + lo < 0.0:
        t = -lo
        l_lo = True
    for i in range(n):
        v = rp[i] + t
        st[OUT + i] = 0.0 if v < 0.0 else 1.0 if v > 1.0 else v
    st[LIMITS] = 1.0 if l_rp else 0.0
    st[LIMITS + 1] = 1.0 if l_yaw else 0.0
    st[LIMITS + 2] = 1.0 if l_lo else 0.0
    st[LIMITS + 3] = 1.0 if l_up else 0.0


@njit(cache=True)
def cascade(st, gn, fac, thr_mode, thr, vd, accel_d, vd_target, tilt_cos, dt, q, qt, yaw_rate_ff, rates, spin_min):
    """Copter's PID branch after the mode: the throttle (`thr` itself in throttle mode, else
    update_z_vel's), angle_to_rate for the estimate q and target qt (quaternions),
    rate_to_torque, mix and max(output, spin_min). Returns the throttle."""
    lim_rp, lim_yaw = st[LIMITS] != 0.0, st[LIMITS + 1] != 0.0
    lim_lo, lim_up = st[LIMITS + 2] != 0.0, st[LIMITS + 3] != 0.0
    if not thr_mode:
        a_t = gn[VEL_Z_P] * (vd_target - vd)
        amax = gn[VEL_Z_P + 1]
        a_t = a_t if a_t < amax else amax
        a_t = a_t if a_t > -amax else -amax
        st[ACCEL_T] = a_t
        up_t, up_m = -a_t, -accel_d
        pushing_up = (up_t - up_m) > 0.0
        limit = (lim_up and pushing_up) or (lim_lo and not pushing_up)
        out = pid_update(st, gn, 0, up_t, up_m, dt, limit)
        thr = gn[VEL_Z_P + 2] + out
        thr = thr / (0.5 if 0.5 > tilt_cos else tilt_cos)
    # the rotation from the estimate to the target: conj(q) * qt (frames.quat_mul)
    aw, ax, ay, az = q[0], -q[1], -q[2], -q[3]
    bw, bx, by, bz = qt
    e0 = aw * bw - ax * bx - ay * by - az * bz
    e1 = aw * bx + ax * bw + ay * bz - az * by
    e2 = aw * by - ax * bz + ay * bw + az * bx
    e3 = aw * bz + ax * by - ay * bx + az * bw
    if e0 < 0.0:
        e0, e1, e2, e3 = -e0, -e1, -e2, -e3
    s = math.sqrt(e1 * e1 + e2 * e2 + e3 * e3)
    if s > 1e-9:
        ang = 2.0 * math.atan2(s, e0)
        k = ang / s
        x0, x1, x2 = e1 * k, e2 * k, e3 * k
    else:
        x0, x1, x2 = 2.0 * e1, 2.0 * e2, 2.0 * e3
    r0 = sqrt_controller(x0, gn[ANG_P], gn[ANG_P + 3])
    r1 = sqrt_controller(x1, gn[ANG_P + 1], gn[ANG_P + 4])
    r2 = sqrt_controller(x2, gn[ANG_P + 2], gn[ANG_P + 5]) + yaw_rate_ff
    r0 = clamp_rate(r0, gn[ANG_P + 6])
    r1 = clamp_rate(r1, gn[ANG_P + 7])
    r2 = clamp_rate(r2, gn[ANG_P + 8])
    st[RATE_T], st[RATE_T + 1], st[RATE_T + 2] = r0, r1, r2
    roll = pid_update(st, gn, 1, r0, rates[0], dt, lim_rp) + gn[PID_N + 3] * st[PID_N + 1]
    pitch = pid_update(st, gn, 2, r1, rates[1], dt, lim_rp) + gn[2 * PID_N + 3] * st[2 * PID_N + 1]
    yaw = pid_update(st, gn, 3, r2, rates[2], dt, lim_yaw) + gn[3 * PID_N + 3] * st[3 * PID_N + 1]
    mix(st, fac, thr, roll, pitch, yaw)
    for i in range(OUT, OUT + fac.shape[1]):
        v = st[i]
        st[i] = spin_min if spin_min > v else v
    return thr
