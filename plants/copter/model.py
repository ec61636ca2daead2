"""Seed 002 quadcopter: 6-DoF rigid body in NED with motor lag, drag and ground contact.

State x (17): position NED (m), velocity NED (m/s), attitude quaternion body->NED (w, x, y, z),
body rates FRD (rad/s), rotor speeds (rad/s). Inputs u (7): four motor commands in 0..1
(fraction of full thrust) and the wind velocity NED (m/s). Pure: no RNG, clock or I/O.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from types import FunctionType

from autopilot.airframe import RotorLayout, plus_layout
from plants.copter.seed import SEED_002, QuadcopterParams

STATE_NAMES = (
    "pn_m",
    "pe_m",
    "pd_m",
    "vn_mps",
    "ve_mps",
    "vd_mps",
    "qw",
    "qx",
    "qy",
    "qz",
    "p_rads",
    "q_rads",
    "r_rads",
    "w1_rads",
    "w2_rads",
    "w3_rads",
    "w4_rads",
)
INPUT_NAMES = ("m1_norm", "m2_norm", "m3_norm", "m4_norm", "wind_n_mps", "wind_e_mps", "wind_d_mps")

GROUND_FRICTION_PER_S = 20.0  # horizontal velocity decay while resting on the ground


class Quadcopter:
    """Truth physics of the seed 002 airframe; see plants/copter/seed.py."""

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, params: QuadcopterParams = SEED_002, layout: RotorLayout | None = None) -> None:
        self.params = params
        self.layout = layout or plus_layout(params.arm_m)
        p = params
        self._km_eff = p.km_nm_s2 * (p.arm_m if p.yaw_moment_uses_arm else 1.0)
        self._wmax = p.rotor_speed_max_rads
        self._wc_key: tuple | None = None
        self._lag_dt = -1.0
        self._lag = (1.0, 1.0)
        self._wc = (0.0, 0.0, 0.0, 0.0)
        (self._rigid, self._rk4, self._rigid_sq, self._step_lag, self._specific_force, self._compile) = _make_rigid(
            p, self.layout, self._km_eff
        )
        if self._step_lag.__name__ == "compiled_step":  # MAVSITL_JIT=1
            self._use_whole_step()

    def use_compiled_step(self) -> bool:
        """Swap in the numba-compiled physics step (plants/copter/jit.py: the same IEEE
        operations in the same order, checked bit for bit when it loads) unless MAVSITL_JIT
        is 0 or numba is missing; True if the compiled step is in use. Safe to call from
        another thread while the vehicle runs: each step uses one kernel or the other, and
        both give the same bits, so the trajectory does not depend on when the swap happens."""
        if self._step_lag.__name__ == "compiled_step":
            return True
        from plants.copter import jit

        if not jit.allowed():
            return False
        step = self._compile(quiet=not jit.forced())
        if step is None:
            return False
        self._step_lag = step
        self._use_whole_step()
        return True

    def _use_whole_step(self) -> None:
        """With the compiled step_lag in use: `step` itself as one compiled call where it
        gives the same bits (plants/copter/jit.py whole_step); an instance attribute."""
        from plants.copter import jit

        if self.params.motor_tau_s > 0.0:
            fast = jit.whole_step(self, self._step_lag)
            if fast is not None:
                self.step = fast

    # -- model ------------------------------------------------------------------------------
    def initial_state(self, yaw_rad: float = 0.0) -> list[float]:
        """At rest on the ground at the origin, motors stopped."""
        h = 0.5 * yaw_rad
        return [0.0] * 6 + [math.cos(h), 0.0, 0.0, math.sin(h)] + [0.0] * 7

    def rotor_speed_command(self, cmd: float) -> float:
        """Commanded rotor speed for a thrust-fraction command (thrust-linearised ESC)."""
        if not cmd > 0.0:  # also catches NaN
            return 0.0
        if cmd >= 1.0:
            return self._wmax
        return self._wmax * math.sqrt(cmd)

    def derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """dx/dt for state x and input u (see module docstring)."""
        return self._deriv(t_s, x, (*u, *self._speed_commands(u)))

    def specific_force_frd(self, x: Sequence[float], u: Sequence[float]) -> tuple[float, float, float]:
        """What an ideal accelerometer at the centre of mass reads (m/s^2, FRD): the
        non-gravitational acceleration (thrust, drag, ground reaction) in the body frame.
        The same arithmetic as derivatives() (rotor speeds are states, so u[:4] do not enter)."""
        return self._specific_force(x, u[4], u[5], u[6])

    def paper_derivatives(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """The seed's idealised model (digest §10 "paper mode"): 13 rigid-body states, inputs
        the four squared rotor speeds (rad^2/s^2, any sign, no limit, no lag) then the wind."""
        return self._rigid_sq(x, u[:4], u)

    def _speed_commands(self, u: Sequence[float]) -> tuple[float, float, float, float]:
        key = (u[0], u[1], u[2], u[3])
        if key != self._wc_key:  # commands change at the control rate only
            c = self.rotor_speed_command
            self._wc_key, self._wc = key, (c(u[0]), c(u[1]), c(u[2]), c(u[3]))
        return self._wc

    def _deriv(self, t_s: float, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """Derivatives with u extended by the four commanded rotor speeds (u[7:11])."""
        out = self._rigid(x, x[13:17], u)
        tau = self.params.motor_tau_s
        if tau > 0.0:
            out += [(u[7] - x[13]) / tau, (u[8] - x[14]) / tau, (u[9] - x[15]) / tau, (u[10] - x[16]) / tau]
        else:
            out += [0.0, 0.0, 0.0, 0.0]
        return out

    def _rigid_deriv(self, x: Sequence[float], w: Sequence[float], u: Sequence[float]) -> list[float]:
        """Derivatives of the 13 rigid-body states for rotor speeds w (see _make_rigid)."""
        return self._rigid(x, w, u)

    # -- stepping ---------------------------------------------------------------------------
    def step(self, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
        """Advance one fixed step: the rigid body by classic RK4, the linear first-order motor
        lag by its exact solution (the command is held over the step, so the rotor speed at
        the RK4 stages is known in closed form). Then apply the ground and quaternion
        constraints."""
        wc = self._speed_commands(u)
        tau = self.params.motor_tau_s
        if tau > 0.0:
            if dt_s != self._lag_dt:
                self._lag_dt = dt_s
                self._lag = (math.exp(-0.5 * dt_s / tau), math.exp(-dt_s / tau))
            xn = self._step_lag(x, wc[0], wc[1], wc[2], wc[3], self._lag[0], self._lag[1], u[4], u[5], u[6], dt_s)
            if xn[2] >= 0.0:  # on the ground: the rest of constrain()
                return self.constrain(xn, normalised=True)
            return xn
        w0 = wh = w1 = list(wc)
        xn = self._rk4(x, w0, wh, w1, u, dt_s)
        xn.extend(w1)
        return self.constrain(xn)

    def constrain(self, x: list[float], normalised: bool = False) -> list[float]:
        """Renormalise the quaternion (unless `normalised`); keep the body on or above the
        ground; no negative rotor speed."""
        if not normalised:
            n = math.sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9])
            x[6] /= n
            x[7] /= n
            x[8] /= n
            x[9] /= n
        if x[2] >= 0.0:
            x[2] = 0.0
            if x[5] > 0.0:
                x[5] = 0.0
            if self.thrust_n(x) < self.params.mass_kg * self.params.gravity_mps2:
                # sitting on its legs: level, no rotation, keep heading
                yaw = math.atan2(2 * (x[6] * x[9] + x[7] * x[8]), 1 - 2 * (x[8] ** 2 + x[9] ** 2))
                x[6], x[7], x[8], x[9] = math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)
                x[10] = x[11] = x[12] = 0.0
        for i in range(13, 17):
            if x[i] < 0.0:
                x[i] = 0.0
        return x

    def thrust_n(self, x: Sequence[float]) -> float:
        kf = self.params.kf_n_s2
        return kf * (x[13] ** 2 + x[14] ** 2 + x[15] ** 2 + x[16] ** 2)


def _make_rigid(p: QuadcopterParams, layout: RotorLayout, km: float):
    """The rigid-body equations with every constant bound in closures. Returns
    `rigid(x, w, u)` (the 13 derivatives for rotor speeds w) and `rk4(x, w0, wh, w1, u, dt)`,
    classic RK4 unrolled over scalars because it is the simulator's hot path (about 2x faster
    than the generic integrator; a test holds the two equal)."""
    kf, m, g = p.kf_n_s2, p.mass_kg, p.gravity_mps2
    kdrag = 0.5 * p.air_density_kgpm3 * p.drag_cda_m2 / m
    ixx, iyy, izz, c = p.ixx_kgm2, p.iyy_kgm2, p.izz_kgm2, p.rot_damping_nms
    (ry1, ry2, ry3, ry4) = (r.y_m for r in layout.rotors)
    (rx1, rx2, rx3, rx4) = (r.x_m for r in layout.rotors)
    (rz1, rz2, rz3, rz4) = (r.yaw_sign for r in layout.rotors)
    fric = GROUND_FRICTION_PER_S
    sqrt = math.sqrt
    kyz, kzx, kxy = (izz - iyy), (ixx - izz), (iyy - ixx)

    def forces_sq(s1, s2, s3, s4):
        """Thrust acceleration and torques from squared rotor speeds (any sign in paper mode)."""
        return (
            kf * (s1 + s2 + s3 + s4) / m,
            -kf * (ry1 * s1 + ry2 * s2 + ry3 * s3 + ry4 * s4),
            kf * (rx1 * s1 + rx2 * s2 + rx3 * s3 + rx4 * s4),
            km * (rz1 * s1 + rz2 * s2 + rz3 * s3 + rz4 * s4),
        )

    def forces(w):
        w1, w2, w3, w4 = w
        s1, s2, s3, s4 = w1 * w1, w2 * w2, w3 * w3, w4 * w4  # forces_sq inlined: hot path
        return (
            kf * (s1 + s2 + s3 + s4) / m,
            -kf * (ry1 * s1 + ry2 * s2 + ry3 * s3 + ry4 * s4),
            kf * (rx1 * s1 + rx2 * s2 + rx3 * s3 + rx4 * s4),
            km * (rz1 * s1 + rz2 * s2 + rz3 * s3 + rz4 * s4),
        )

    ns = dict(
        kf=kf,
        m=m,
        g=g,
        kdrag=kdrag,
        ixx=ixx,
        iyy=iyy,
        izz=izz,
        c=c,
        fric=fric,
        sqrt=sqrt,
        kyz=kyz,
        kzx=kzx,
        kxy=kxy,
        km=km,
        ry1=ry1,
        ry2=ry2,
        ry3=ry3,
        ry4=ry4,
        rx1=rx1,
        rx2=rx2,
        rx3=rx3,
        rx4=rx4,
        rz1=rz1,
        rz2=rz2,
        rz3=rz3,
        rz4=rz4,
    )
    deriv = FunctionType(_DERIV_CODE, ns)
    python_step_lag = FunctionType(_STEP_LAG_CODE, ns)
    from plants.copter import jit

    def compiled_step_lag(quiet: bool = False):
        """The same step compiled by numba and checked bit for bit, or None (plants/copter/jit.py)."""
        return jit.load(ns, p.rotor_speed_max_rads, python_step_lag, _step_lag_source(), quiet=quiet)

    step_lag = python_step_lag
    if jit.forced():  # MAVSITL_JIT=1: compiled from the start
        step_lag = compiled_step_lag() or python_step_lag
    specific_force = FunctionType(_SPECIFIC_FORCE_CODE, ns)

    def rk4(x, w0, wh, w1, u, dt):
        pn, pe, pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr = x[:13]
        un, ue, ud = u[4], u[5], u[6]
        f0, fh, f1 = forces(w0), forces(wh), forces(w1)
        h = 0.5 * dt
        a = deriv(pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr, f0, un, ue, ud)
        # stage 2 state = x + h * k1 (the position derivative is the velocity)
        vn2, ve2, vd2 = vn + h * a[0], ve + h * a[1], vd + h * a[2]
        b = deriv(
            pd + h * vd,
            vn2,
            ve2,
            vd2,
            qw + h * a[3],
            qx + h * a[4],
            qy + h * a[5],
            qz + h * a[6],
            wp + h * a[7],
            wq + h * a[8],
            wr + h * a[9],
            fh,
            un,
            ue,
            ud,
        )
        vn3, ve3, vd3 = vn + h * b[0], ve + h * b[1], vd + h * b[2]
        cc = deriv(
            pd + h * vd2,
            vn3,
            ve3,
            vd3,
            qw + h * b[3],
            qx + h * b[4],
            qy + h * b[5],
            qz + h * b[6],
            wp + h * b[7],
            wq + h * b[8],
            wr + h * b[9],
            fh,
            un,
            ue,
            ud,
        )
        vn4, ve4, vd4 = vn + dt * cc[0], ve + dt * cc[1], vd + dt * cc[2]
        d = deriv(
            pd + dt * vd3,
            vn4,
            ve4,
            vd4,
            qw + dt * cc[3],
            qx + dt * cc[4],
            qy + dt * cc[5],
            qz + dt * cc[6],
            wp + dt * cc[7],
            wq + dt * cc[8],
            wr + dt * cc[9],
            f1,
            un,
            ue,
            ud,
        )
        s = dt / 6.0
        return [
            pn + s * (vn + 2.0 * (vn2 + vn3) + vn4),
            pe + s * (ve + 2.0 * (ve2 + ve3) + ve4),
            pd + s * (vd + 2.0 * (vd2 + vd3) + vd4),
            vn + s * (a[0] + 2.0 * (b[0] + cc[0]) + d[0]),
            ve + s * (a[1] + 2.0 * (b[1] + cc[1]) + d[1]),
            vd + s * (a[2] + 2.0 * (b[2] + cc[2]) + d[2]),
            qw + s * (a[3] + 2.0 * (b[3] + cc[3]) + d[3]),
            qx + s * (a[4] + 2.0 * (b[4] + cc[4]) + d[4]),
            qy + s * (a[5] + 2.0 * (b[5] + cc[5]) + d[5]),
            qz + s * (a[6] + 2.0 * (b[6] + cc[6]) + d[6]),
            wp + s * (a[7] + 2.0 * (b[7] + cc[7]) + d[7]),
            wq + s * (a[8] + 2.0 * (b[8] + cc[8]) + d[8]),
            wr + s * (a[9] + 2.0 * (b[9] + cc[9]) + d[9]),
        ]

    def rigid(x, w, u):
        return [
            x[3],
            x[4],
            x[5],
            *deriv(x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12], forces(w), u[4], u[5], u[6]),
        ]

    def rigid_sq(x, s, u):
        return [
            x[3],
            x[4],
            x[5],
            *deriv(
                x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12], forces_sq(*s), u[4], u[5], u[6]
            ),
        ]

    return rigid, rk4, rigid_sq, step_lag, specific_force, compiled_step_lag


# -- the equations, written once as source text ------------------------------------------------
# The derivative of the 13 rigid-body states (velocity, quaternion, body rates) is one template,
# expanded into `deriv` (a function) and four times into `step_lag` (classic RK4 with the motor
# lag's exact solution and the quaternion renormalisation, in one function without calls:
# the simulator's hot path). Substituted names are always plain variables, so every
# expansion does the same floating-point operations in the same order (float literals where
# the closure form had integers: the same values, without an int-to-float conversion).
_FORCES = """\
{o}s1, {o}s2, {o}s3, {o}s4 = {w1} * {w1}, {w2} * {w2}, {w3} * {w3}, {w4} * {w4}
{o}tm = kf * ({o}s1 + {o}s2 + {o}s3 + {o}s4) / m
{o}tx = -kf * (ry1 * {o}s1 + ry2 * {o}s2 + ry3 * {o}s3 + ry4 * {o}s4)
{o}ty = kf * (rx1 * {o}s1 + rx2 * {o}s2 + rx3 * {o}s3 + rx4 * {o}s4)
{o}tz = km * (rz1 * {o}s1 + rz2 * {o}s2 + rz3 * {o}s3 + rz4 * {o}s4)
"""

_DERIV_TRANS = """\
{o}an, {o}ae, {o}ad = {vn} - un, {ve} - ue, {vd} - ud
{o}kd = kdrag * sqrt({o}an * {o}an + {o}ae * {o}ae + {o}ad * {o}ad)
{o}0 = -2.0 * ({qx} * {qz} + {qw} * {qy}) * {f}tm - {o}kd * {o}an
{o}1 = -2.0 * ({qy} * {qz} - {qw} * {qx}) * {f}tm - {o}kd * {o}ae
{o}2 = -(1.0 - 2.0 * ({qx} * {qx} + {qy} * {qy})) * {f}tm - {o}kd * {o}ad + g
if {pd} >= 0.0 and {o}2 >= 0.0 and {vd} >= 0.0:
    # resting on the ground: the normal force cancels the push, friction stops sliding
    {o}2 = 0.0
    {o}0 -= fric * {vn}
    {o}1 -= fric * {ve}
"""

_DERIV_ROT = """\
{o}3 = 0.5 * (-{qx} * {wp} - {qy} * {wq} - {qz} * {wr})
{o}4 = 0.5 * ({qw} * {wp} + {qy} * {wr} - {qz} * {wq})
{o}5 = 0.5 * ({qw} * {wq} - {qx} * {wr} + {qz} * {wp})
{o}6 = 0.5 * ({qw} * {wr} + {qx} * {wq} - {qy} * {wp})
{o}7 = ({f}tx - c * {wp} - kyz * {wq} * {wr}) / ixx
{o}8 = ({f}ty - c * {wq} - kzx * {wp} * {wr}) / iyy
{o}9 = ({f}tz - c * {wr} - kxy * {wp} * {wq}) / izz
"""

_DERIV = _DERIV_TRANS + _DERIV_ROT

_STATE = ("pd", "vn", "ve", "vd", "qw", "qx", "qy", "qz", "wp", "wq", "wr")


def _indent(text: str) -> str:
    return "".join("    " + line + "\n" for line in text.splitlines())


def _deriv_source() -> str:
    body = _DERIV.format(o="d", f="f", **{k: k for k in _STATE})
    return (
        "def deriv(pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr, f, un, ue, ud):\n"
        "    ftm, ftx, fty, ftz = f\n" + _indent(body) + "    return (d0, d1, d2, d3, d4, d5, d6, d7, d8, d9)\n"
    )


def _stage(o: str, f: str, base: str, k: str | None, h: str) -> str:
    """Source of one RK4 stage: the stage state x + h * k (the position derivative is the
    velocity), then the derivative into o0..o9 with the rotor forces named by f."""
    if k is None:
        names = dict(pd="pd", vn="vn", ve="ve", vd="vd", qw="qw", qx="qx", qy="qy", qz="qz", wp="wp", wq="wq", wr="wr")
        return _DERIV.format(o=o, f=f, **names)
    v = {"vn": 0, "ve": 1, "vd": 2, "qw": 3, "qx": 4, "qy": 5, "qz": 6, "wp": 7, "wq": 8, "wr": 9}
    lines = [f"{o}pd = pd + {h} * {base}"]
    for name, i in v.items():
        lines.append(f"{o}{name} = {name} + {h} * {k}{i}")
    names = {n: f"{o}{n}" for n in _STATE}
    return "\n".join(lines) + "\n" + _DERIV.format(o=o, f=f, **names)


def _step_lag_source() -> str:
    src = [
        "def step_lag(x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt):",
        "    pn, pe, pd, vn, ve, vd, qw, qx, qy, qz, wp, wq, wr, r1, r2, r3, r4 = x",
        "    # the motor lag solved exactly over the step: speeds at t, t + dt/2, t + dt",
        "    h1, h2, h3, h4 = c1 + (r1 - c1) * lh, c2 + (r2 - c2) * lh, c3 + (r3 - c3) * lh, c4 + (r4 - c4) * lh",
        "    e1, e2, e3, e4 = c1 + (r1 - c1) * l1, c2 + (r2 - c2) * l1, c3 + (r3 - c3) * l1, c4 + (r4 - c4) * l1",
        "    h = 0.5 * dt",
    ]
    body = (
        _FORCES.format(o="f0", w1="r1", w2="r2", w3="r3", w4="r4")
        + _FORCES.format(o="fh", w1="h1", w2="h2", w3="h3", w4="h4")
        + _FORCES.format(o="f1", w1="e1", w2="e2", w3="e3", w4="e4")
        + _stage("a", "f0", "", None, "h")
        + _stage("b", "fh", "vd", "a", "h")
        + _stage("k", "fh", "bvd", "b", "h")
        + _stage("d", "f1", "kvd", "k", "dt")
    )
    src.append(_indent(body).rstrip("\n"))
    src += [
        "    s = dt / 6.0",
        "    qw = qw + s * (a3 + 2.0 * (b3 + k3) + d3)",
        "    qx = qx + s * (a4 + 2.0 * (b4 + k4) + d4)",
        "    qy = qy + s * (a5 + 2.0 * (b5 + k5) + d5)",
        "    qz = qz + s * (a6 + 2.0 * (b6 + k6) + d6)",
        "    n = sqrt(qw * qw + qx * qx + qy * qy + qz * qz)",
        "    out = [pn + s * (vn + 2.0 * (bvn + kvn) + dvn), pe + s * (ve + 2.0 * (bve + kve) + dve),",
        "           pd + s * (vd + 2.0 * (bvd + kvd) + dvd),",
        "           vn + s * (a0 + 2.0 * (b0 + k0) + d0), ve + s * (a1 + 2.0 * (b1 + k1) + d1),",
        "           vd + s * (a2 + 2.0 * (b2 + k2) + d2),",
        "           qw / n, qx / n, qy / n, qz / n,",
        "           wp + s * (a7 + 2.0 * (b7 + k7) + d7), wq + s * (a8 + 2.0 * (b8 + k8) + d8),",
        "           wr + s * (a9 + 2.0 * (b9 + k9) + d9), e1, e2, e3, e4]",
        "    if out[2] >= 0.0:",
        "        return out       # the caller applies the ground constraint",
        "    for i in range(13, 17):",
        "        if out[i] < 0.0:",
        "            out[i] = 0.0",
        "    return out",
    ]
    return "\n".join(src) + "\n"


def _specific_force_source() -> str:
    body = _FORCES.format(o="f", w1="r1", w2="r2", w3="r3", w4="r4") + _DERIV_TRANS.format(
        o="d", f="f", **{k: k for k in _STATE}
    )
    return (
        "def specific_force(x, un, ue, ud):\n"
        "    pd, vn, ve, vd, qw, qx, qy, qz = x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9]\n"
        "    r1, r2, r3, r4 = x[13], x[14], x[15], x[16]\n" + _indent(body) + "    fn, fe, fd = d0, d1, d2 - g\n"
        "    return ((1.0 - 2.0 * (qy * qy + qz * qz)) * fn + 2.0 * (qx * qy + qw * qz) * fe + 2.0 * (qx * qz - qw * qy) * fd,\n"
        "            2.0 * (qx * qy - qw * qz) * fn + (1.0 - 2.0 * (qx * qx + qz * qz)) * fe + 2.0 * (qy * qz + qw * qx) * fd,\n"
        "            2.0 * (qx * qz + qw * qy) * fn + 2.0 * (qy * qz - qw * qx) * fe + (1.0 - 2.0 * (qx * qx + qy * qy)) * fd)\n"
    )


_SPECIFIC_FORCE_CODE = compile(_specific_force_source(), "<plants.copter.model specific_force>", "exec").co_consts[0]
_DERIV_CODE = compile(_deriv_source(), "<plants.copter.model deriv>", "exec").co_consts[0]
_STEP_LAG_CODE = compile(_step_lag_source(), "<plants.copter.model step_lag>", "exec").co_consts[0]
