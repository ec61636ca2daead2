"""The quadcopter's physics step compiled by numba (a dependency; the pure-Python step is
the fallback where it is missing).

The kernel is the same generated source as the pure-Python `step_lag` (plants/copter/model.py),
compiled by numba without fast-math, so it does the same IEEE operations in the same order:
at load it is checked bit for bit against the Python step on a set of states, and refused
(with a warning) if any result differs. Importing numba takes a second or more, so nothing
here is imported at start-up: the CLI swaps the compiled step in after the first
HEARTBEAT when the run is unpaced or falls behind a fast pace (`Quadcopter.use_compiled_step`,
runner.COMPILE_MIN_SPEEDUP and BEHIND_SIM_S), MAVSITL_JIT=1 compiles it whenever a Quadcopter is built,
MAVSITL_JIT=0 never. The source is written once to a cache folder (MAVSITL_JIT_DIR,
default ~/.cache/mavsitl/jit) so numba's cache=True can keep the machine code.
"""

from __future__ import annotations

import copy
import hashlib
import importlib
import math
import os
import random
import sys

CONSTANTS = (
    "kf",
    "m",
    "g",
    "kdrag",
    "ixx",
    "iyy",
    "izz",
    "c",
    "fric",
    "kyz",
    "kzx",
    "kxy",
    "km",
    "ry1",
    "ry2",
    "ry3",
    "ry4",
    "rx1",
    "rx2",
    "rx3",
    "rx4",
    "rz1",
    "rz2",
    "rz3",
    "rz4",
)


_LOADED: dict = {}


def forced() -> bool:
    """MAVSITL_JIT=1: every Quadcopter compiles its step when it is built."""
    return os.environ.get("MAVSITL_JIT", "") not in ("", "0")


def allowed() -> bool:
    """Unless MAVSITL_JIT=0, `Quadcopter.use_compiled_step()` may swap the compiled step in
    (the CLI's warm-up thread does, after the first HEARTBEAT)."""
    return os.environ.get("MAVSITL_JIT", "") != "0"


def kernel_source(src: str, k: tuple, wmax: float) -> str:
    """The numba module made from the Python `step_lag` source `src`:
    `step_lag(x, c1..c4, lh, l1, un, ue, ud, dt)` -> 17-tuple, without the rotor clamp (the
    caller's), and `step_cmd(x, m1..m4, lh, l1, un, ue, ud, dt)`, the whole of
    Quadcopter.step in flight: the rotor speed commands for the motor commands m1..m4, as
    Quadcopter.rotor_speed_command, the step and the rotor clamp. The constants k (CONSTANTS
    order) and the top rotor speed wmax are written into the source (a global tuple is a
    compile-time constant to numba: passing it costs more per call than the step itself)."""
    head, body = src.split("\n", 1)
    assert head == "def step_lag(x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt):"
    body = body.replace("    out = [", "    out = (").replace("e1, e2, e3, e4]", "e1, e2, e3, e4)")
    body = body[: body.index("    if out[2] >= 0.0:")] + "    return out\n"
    return (
        "from math import sqrt\n\nfrom numba import njit\n\n"
        f"K = ({', '.join(repr(v) for v in k)})\nWMAX = {wmax!r}\n\n\n@njit(cache=True)\n"
        f"{head}\n    {', '.join(CONSTANTS)} = K\n" + body + _STEP_CMD
    )


_STEP_CMD = """

@njit(cache=True)
def speed_command(cmd):
    if not cmd > 0.0:
        return 0.0
    if cmd >= 1.0:
        return WMAX
    return WMAX * sqrt(cmd)


@njit(cache=True)
def step_cmd(x, m1, m2, m3, m4, lh, l1, un, ue, ud, dt):
    c1, c2, c3, c4 = speed_command(m1), speed_command(m2), speed_command(m3), speed_command(m4)
    out = step_lag(x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt)
    e1, e2, e3, e4 = out[13], out[14], out[15], out[16]
    if out[2] < 0.0:
        if e1 < 0.0:
            e1 = 0.0
        if e2 < 0.0:
            e2 = 0.0
        if e3 < 0.0:
            e3 = 0.0
        if e4 < 0.0:
            e4 = 0.0
    return out[:13] + (e1, e2, e3, e4)
"""


def load(ns: dict, wmax: float, python_step, python_source: str, quiet: bool = False):
    """The compiled step for the constants in `ns` and top rotor speed `wmax`, or None
    (numba missing, or the check against `python_step`, whose source is `python_source`,
    failed). `quiet`: no warning when numba is missing."""
    try:
        import numba  # noqa: F401
    except ImportError:
        if not quiet:
            print("warning: MAVSITL_JIT=1 but numba is not installed; pure-Python physics", file=sys.stderr)
        return None
    k = tuple(float(ns[n]) for n in CONSTANTS)
    src = kernel_source(python_source, k, float(wmax))
    folder = os.environ.get("MAVSITL_JIT_DIR") or os.path.join(os.path.expanduser("~"), ".cache", "mavsitl", "jit")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"copter_step_{hashlib.sha256(src.encode()).hexdigest()[:16]}.py")
    if not os.path.exists(path):
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w") as fh:
            fh.write(src)
        os.replace(tmp, path)
    mod = _LOADED.get(path)
    if mod is None:
        if folder not in sys.path:  # numba's cache re-imports the module by name
            sys.path.append(folder)
        mod = _LOADED[path] = importlib.import_module(os.path.basename(path)[:-3])
    fn = mod.step_lag

    def compiled_step(x, c1, c2, c3, c4, lh, l1, un, ue, ud, dt):
        """The Python step_lag's result: the kernel's state, then its rotor clamp in flight."""
        out = list(fn(tuple(x), c1, c2, c3, c4, lh, l1, un, ue, ud, dt))
        if out[2] < 0.0 and (out[13] < 0.0 or out[14] < 0.0 or out[15] < 0.0 or out[16] < 0.0):
            for i in range(13, 17):
                if out[i] < 0.0:
                    out[i] = 0.0
        return out

    step = compiled_step

    rng = random.Random(1)
    for _ in range(200):  # bit-for-bit against the Python step, else refuse
        x = [rng.uniform(-3.0, 3.0) for _ in range(17)]
        x[2] = -abs(x[2]) - 0.5
        x[13:17] = [rng.uniform(0.0, 2600.0) for _ in range(4)]
        args = [rng.uniform(0.0, 2600.0) for _ in range(4)] + [0.98, 0.96, 1.0, -0.5, 0.2, 1 / 1200]
        want = python_step(list(x), *args)
        if step(list(x), *args) != want:
            print("warning: the compiled physics step differs from the Python one; not used", file=sys.stderr)
            return None
    step.kernel_cmd = mod.step_cmd
    return step


def whole_step(plant, step_lag):
    """`plant.step` (Quadcopter.step, motor lag on) as one call of the compiled step with
    its rotor speed commands (`step_lag` is `load`'s result), or None if the check against
    `plant.step` on random states and commands finds one bit different. Safe while another
    thread steps `plant`: the check runs on a copy."""
    kern = step_lag.kernel_cmd
    tau, constrain = plant.params.motor_tau_s, plant.constrain
    lag = [-1.0, 1.0, 1.0]  # the dt the motor-lag factors are for, then the factors

    def fast_step(t_s, x, u, dt_s):
        """Quadcopter.step's result, with the ground constraint still the plant's."""
        if dt_s != lag[0]:
            lag[:] = dt_s, math.exp(-0.5 * dt_s / tau), math.exp(-dt_s / tau)
        xn = list(kern(tuple(x), u[0], u[1], u[2], u[3], lag[1], lag[2], u[4], u[5], u[6], dt_s))
        if xn[2] >= 0.0:
            return constrain(xn, normalised=True)
        return xn

    ref = copy.copy(plant)  # its own command and lag caches: the flight may be using plant's
    rng = random.Random(2)
    for i in range(300):
        x = [rng.uniform(-3.0, 3.0) for _ in range(17)]
        x[2] = rng.choice([-abs(x[2]) - 0.5, 0.0, rng.uniform(-0.01, 0.01)])
        x[13:17] = [rng.choice([0.0, rng.uniform(0.0, 2600.0)]) for _ in range(4)]
        u = [rng.choice([0.0, -0.1, 1.0, 1.2, rng.uniform(0.0, 1.0)]) for _ in range(4)]
        u += [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-1.0, 1.0)]
        dt = (1 / 1200, 1 / 400)[i % 2]
        if fast_step(0.0, list(x), u, dt) != ref.step(0.0, list(x), u, dt):
            print("warning: the compiled whole physics step differs from the Python one; not used", file=sys.stderr)
            return None
    return fast_step
