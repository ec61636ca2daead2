"""The multicopter's inner loop at the control rate (the PID branch after the mode): the
vertical velocity and acceleration loop, the attitude and rate loops, the mixer and the
spin-min clamp. `python_step` is the reference; `use_kernel` swaps in the same loop compiled
(autopilot/control/cascade_kernel.py) once it gave the same bits on random cases.

Once swapped, the four PIDs, the mixer and its limits keep their state in one float64 array
the kernel works on, and their attributes (Pid.integrator, MotorLimits.throttle_lower, ...)
read and write that array through properties, so resets, gain changes, the law switch's
bumpless transfer, the land detector and the Python methods themselves see and change the
same state as before, without a copy per tick."""

from __future__ import annotations

import math
import random
import struct
import sys

import numpy as np

from autopilot.control.attitude import AttitudeController
from autopilot.control.pid import Pid
from autopilot.frames import euler_to_quat
from autopilot.mixer import Mixer, MotorLimits


def python_step(c, e, dt: float) -> float:
    """One tick for the copter `c` (its pos, att, mixer, targets and params) on the estimate
    `e`: sets c.outputs and returns the throttle."""
    lim = c.mixer.limits
    if c.z_mode == "throttle":
        thr = c._throttle_cmd
        c.pos.reset_z(thr)
    else:
        tilt = math.cos(e.euler_rad[0]) * math.cos(e.euler_rad[1])
        thr = c.pos.update_z_vel(
            e.vel_ned_mps[2], e.accel_ned_mps2[2], c.vd_target, tilt, dt, lim.throttle_lower, lim.throttle_upper
        )
    c.att.angle_to_rate(e.q_ned_frd, c.roll_t, c.pitch_t, c.yaw_t, c.yaw_rate_ff)
    roll, pitch, yaw = c.att.rate_to_torque(e.rates_frd_rads, dt, lim.roll_pitch, lim.yaw)
    out = c.mixer.mix(thr, roll, pitch, yaw)
    spin_min = c.params["MOT_SPIN_MIN"]
    c.outputs = [max(v, spin_min) for v in out]
    return thr


# -- the objects on the kernel's array --------------------------------------------------------
def _slot(i: int, kind):
    def get(self):
        return kind(self._st[self._b + i])

    def set_(self, value) -> None:
        self._st[self._b + i] = value

    return property(get, set_)


class ArrayPid(Pid):
    """A Pid whose state is slots of the kernel's array (one PID_N block at _b) and whose
    gains are also written to the gains array."""

    integrator, target, error, derivative = (_slot(i, float) for i in range(4))
    p_term, d_term, _reset_filter, nan_rejects = _slot(4, float), _slot(5, float), _slot(6, bool), _slot(7, int)

    def set_gains(self, gains) -> None:
        super().set_gains(gains)
        g = gains
        self._gn[self._b : self._b + 8] = (g.p, g.i, g.d, g.ff, g.imax, g.fltt_hz, g.flte_hz, g.fltd_hz)


class ArrayLimits(MotorLimits):
    roll_pitch, yaw, throttle_lower, throttle_upper = (_slot(i, bool) for i in range(4))


class ArrayMixer(Mixer):
    nan_rejects, _last_throttle = _slot(4, int), _slot(5, float)


def _move(obj, cls, st, base: int, names: tuple[str, ...]) -> None:
    """Give obj the class cls with its attributes `names` moved into st[base:]."""
    values = [obj.__dict__.pop(n) for n in names]
    obj._st, obj._b = st, base
    obj.__class__ = cls
    for n, v in zip(names, values):
        setattr(obj, n, v)


_PID_FIELDS = ("integrator", "target", "error", "derivative", "p_term", "d_term", "_reset_filter", "nan_rejects")


def kernel_step(kern, pos, att: AttitudeController, mixer: Mixer):
    """`python_step` for the copter that owns pos, att and mixer, on the compiled kernel
    `kern`: moves their state onto the kernel's array (see the module docstring)."""
    k = kern
    st = np.zeros(k.OUT + mixer.n)
    gn = np.zeros(k.GAINS_N)
    fac = np.array([mixer.rf, mixer.pf, mixer.yf], dtype=float)
    for j, pid in enumerate((pos.accel_pid_z, *att.rate_pids)):
        _move(pid, ArrayPid, st, k.PID_N * j, _PID_FIELDS)
        pid._gn = gn
        pid.set_gains(pid.gains)
    _move(mixer.limits, ArrayLimits, st, k.LIMITS, ("roll_pitch", "yaw", "throttle_lower", "throttle_upper"))
    _move(mixer, ArrayMixer, st, k.LIMITS, ("nan_rejects", "_last_throttle"))
    seen = [None, None]
    run, out_slice, rate_t, accel_t = k.cascade, slice(k.OUT, k.OUT + mixer.n), slice(k.RATE_T, k.RATE_T + 3), k.ACCEL_T

    def step(c, e, dt: float) -> float:
        if att.gains is not seen[0] or pos.gains is not seen[1]:
            ag, pg = seen[0], seen[1] = att.gains, pos.gains
            gn[k.ANG_P : k.VEL_Z_P] = (*ag.ang_p, *ag.accel_max_rads2, *ag.rate_max_rads)
            gn[k.VEL_Z_P : k.GAINS_N] = (pg.vel_z_p, pg.accel_z_max_mps2, pg.hover_throttle)
        throttle = c.z_mode == "throttle"
        if throttle:
            thr, tilt = c._throttle_cmd, 1.0
            pos.reset_z(thr)
        else:
            thr, tilt = 0.0, math.cos(e.euler_rad[0]) * math.cos(e.euler_rad[1])
        key = (c.roll_t, c.pitch_t, c.yaw_t)
        if key != att._qt_key:  # AttitudeController.angle_to_rate's cache
            att._qt_key, att._qt = key, euler_to_quat(*key)
        vd_t = c.vd_target
        thr = run(
            st,
            gn,
            fac,
            throttle,
            thr,
            e.vel_ned_mps[2],
            e.accel_ned_mps2[2],
            vd_t,
            tilt,
            dt,
            e.q_ned_frd,
            att._qt,
            c.yaw_rate_ff,
            e.rates_frd_rads,
            c.params["MOT_SPIN_MIN"],
        )
        c.outputs = st[out_slice].tolist()
        att.rate_target = st[rate_t].tolist()
        if not throttle:
            pos.vel_target_ned[2], pos.accel_target_ned[2] = vd_t, float(st[accel_t])
        return thr

    return step


# -- the check before the swap ---------------------------------------------------------------
def _random_copter(rng: random.Random, layout, seed_gains):
    """A copter-shaped namespace (what python_step reads) with random gains and targets."""
    from types import SimpleNamespace

    from autopilot.control.attitude import AttitudeGains
    from autopilot.control.pid import PidGains
    from autopilot.control.position import PositionController, PositionGains

    def pid_gains():
        u = rng.uniform
        z = lambda v: rng.choice([0.0, v])  # noqa: E731
        return PidGains(
            u(0, 2), z(u(0, 3)), z(u(0, 0.05)), z(u(0, 0.5)), u(0, 1), z(u(1, 80)), z(u(1, 80)), z(u(1, 80))
        )

    rng.seed(seed_gains)
    trio = lambda lo, hi: tuple(rng.choice([0.0, rng.uniform(lo, hi)]) for _ in range(3))  # noqa: E731
    ag = AttitudeGains(trio(1, 8), trio(0.5, 20), trio(0.5, 6), (pid_gains(), pid_gains(), pid_gains()))
    pg = PositionGains(1.0, pid_gains(), 1.0, rng.uniform(1, 8), pid_gains(), 2.0, 5.0, 0.5, rng.uniform(0.2, 0.6))
    return SimpleNamespace(
        pos=PositionController(pg), att=AttitudeController(ag), mixer=Mixer(layout), params={}, outputs=[]
    )


def _set_inputs(rng: random.Random, c) -> object:
    """Random targets on c (the same on both copters for the same rng state) and an estimate."""
    from types import SimpleNamespace

    u = rng.uniform
    odd = lambda v: rng.choice([v] * 12 + [math.nan, math.inf])  # noqa: E731
    c.z_mode = rng.choice(["vel", "vel", "vel", "throttle"])
    c._throttle_cmd, c.vd_target = u(-0.2, 1.2), odd(u(-3, 3))
    c.roll_t, c.pitch_t, c.yaw_t, c.yaw_rate_ff = u(-0.6, 0.6), u(-0.6, 0.6), u(-3.2, 3.2), u(-1, 1)
    c.params["MOT_SPIN_MIN"] = rng.choice([0.0, 0.15])
    q = [rng.gauss(0, 1) for _ in range(4)]
    n = math.sqrt(sum(v * v for v in q))
    return SimpleNamespace(
        euler_rad=(u(-0.5, 0.5), u(-0.5, 0.5), u(-3, 3)),
        vel_ned_mps=(0.0, 0.0, odd(u(-3, 3))),
        accel_ned_mps2=(0.0, 0.0, u(-6, 6)),
        q_ned_frd=tuple(v / n for v in q) if rng.random() < 0.97 else (math.nan, 0.0, 0.0, 0.0),
        rates_frd_rads=(odd(u(-3, 3)), u(-3, 3), u(-3, 3)),
    )


def _state(c) -> tuple:
    pids = (c.pos.accel_pid_z, *c.att.rate_pids)
    lim, m = c.mixer.limits, c.mixer
    vals = [getattr(p, n) for p in pids for n in _PID_FIELDS]
    vals += [lim.roll_pitch, lim.yaw, lim.throttle_lower, lim.throttle_upper, m.nan_rejects, m._last_throttle]
    vals += [*c.att.rate_target, c.pos.vel_target_ned[2], c.pos.accel_target_ned[2], *c.outputs]
    # types and bit patterns (-0.0 is not 0.0 here), any NaN the same
    nans = tuple(i for i, v in enumerate(vals) if v != v)
    return tuple(map(type, vals)), nans, struct.pack(f"{len(vals)}d", *(0.0 if v != v else v for v in vals))


def agrees(kern, layout, cases: int = 40, steps: int = 25, seed: int = 1) -> bool:
    """True if the kernel steps random copters (gains, targets, estimates, NaNs, resets,
    throttle mode) to the same bits as python_step, state and outputs after every step."""
    for case in range(cases):
        a = _random_copter(random.Random(), layout, seed * 1000 + case)
        b = _random_copter(random.Random(), layout, seed * 1000 + case)
        fast = kernel_step(kern, b.pos, b.att, b.mixer)
        rng = random.Random(case)
        dt = (1 / 400, 1 / 100, 0.0)[case % 3] if case % 7 else 1 / 400
        for _ in range(steps):
            if rng.random() < 0.05:
                for c in (a, b):
                    c.att.reset()
                    c.pos.reset_z(0.4)
            state = rng.getstate()
            ea = _set_inputs(rng, a)
            rng.setstate(state)
            eb = _set_inputs(rng, b)
            ta, tb = python_step(a, ea, dt), fast(b, eb, dt)
            if _state(a) != _state(b) or not (ta == tb or (ta != ta and tb != tb)):
                return False
    return True


def use_kernel(copter, kern) -> bool:
    """Swap the compiled inner loop into `copter` (its `inner_step`) if `agrees`, else a
    warning and the Python loop stays. The state moves onto the kernel's array at the next
    tick, in the thread that flies (the CLI's warm-up thread calls this while it runs)."""
    if copter.inner_step is not python_step:
        return copter.inner_step.__name__ in ("step", "move_then_step")
    if not agrees(kern, copter.mixer.layout):
        print("warning: the compiled inner loop differs from the Python one; not used", file=sys.stderr)
        return False

    def move_then_step(c, e, dt: float) -> float:
        c.inner_step = kernel_step(kern, c.pos, c.att, c.mixer)
        return c.inner_step(c, e, dt)

    copter.inner_step = move_then_step
    return True
