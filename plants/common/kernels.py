"""One numba-compiled RK4 step for the airship, DORA and 747 kernels (plants/<plant>/kernel.py):
plants.common.integrators.rk4_step's additions in the same order over the compiled derivative
of the plant named by its index, so a step is bit for bit the Python one. Imports numba and
the kernels: load it through plants.common.compiled.kernel only."""

from __future__ import annotations

import numpy as np
from numba import njit

from plants.airship import kernel as airship_kernel
from plants.airship import model as airship_model
from plants.airship.kernel import PLANT as AIRSHIP
from plants.airship.kernel import deriv as _airship
from plants.b747 import kernel as b747_kernel
from plants.b747 import model as b747_model
from plants.b747.kernel import deriv as _b747
from plants.common.compiled import checked, swap_in
from plants.dora import kernel as dora_kernel
from plants.dora import model as dora_model
from plants.dora.kernel import PLANT as DORA
from plants.dora.kernel import deriv as _dora


@njit(cache=True)
def _deriv(plant, k, x, u):
    if plant == AIRSHIP:
        return _airship(k, x, u)
    if plant == DORA:
        return _dora(k, x, u)
    return _b747(k, x, u)


@njit(cache=True)
def _stage(x, d, h):
    out = np.empty(len(x))
    for i in range(len(x)):
        out[i] = x[i] + h * d[i]
    return out


@njit(cache=True)
def rk4(plant, k, x, u, dt):
    """rk4_step of the plant's derivative (x and u arrays); returns the new state."""
    h2 = 0.5 * dt
    a = _deriv(plant, k, x, u)
    b = _deriv(plant, k, _stage(x, a, h2), u)
    c = _deriv(plant, k, _stage(x, b, h2), u)
    d = _deriv(plant, k, _stage(x, c, dt), u)
    h6 = dt / 6.0
    out = np.empty(len(x))
    for i in range(len(x)):
        out[i] = x[i] + h6 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i])
    return out


@njit(cache=True)
def rk4_b747(k, x, u, dt):
    """rk4 of the 747's derivative, then its constrain (one call instead of two)."""
    out = rk4(b747_kernel.PLANT, k, x, u, dt)
    b747_kernel.constrain(k, out)
    return out


# Airship.step and the specific force at the new state, over tuples (plants/airship/kernel.py)
airship_step = airship_kernel.step


class AirshipFast:
    """An Airship's compiled step and specific force. A step also leaves the specific force
    at its new state (the IMU reads it there at the next tick, with the same input), so
    specific_force_frd(x, u) on the list the step returned, still holding those values,
    with an equal u, is that kept result: the same bits as computing it again."""

    def __init__(self, plant) -> None:
        self.k = airship_kernel.constants(plant)
        self._last: tuple | None = None  # (new state list, a copy of it, u list copy, force)

    def step(self, t_s: float, x, u, dt_s: float) -> list[float]:
        r = airship_step(self.k, tuple(x), tuple(u), dt_s)
        xn = list(r[:6])
        self._last = (xn, list(xn), list(u), r[6:])
        return xn

    def specific_force_frd(self, x, u) -> tuple[float, float, float]:
        last = self._last
        if last is not None and x is last[0] and x == last[1] and u == last[2]:
            return last[3]
        return airship_kernel.specific_force(self.k, tuple(x), tuple(u))

    def after_step(self, t_s: float, x, u, dt_s: float) -> tuple[float, float, float]:
        """The specific force at the state a step reaches, through the kept result."""
        return self.specific_force_frd(self.step(t_s, x, u, dt_s), u)


def rk4_over(plant: int, k: np.ndarray):
    """step(t, x, u, dt) -> list: `rk4` of plant number `plant` with constants k."""

    def step(t_s: float, x, u, dt_s: float) -> list[float]:
        return rk4(plant, k, np.array(x, dtype=float), np.array(u, dtype=float), dt_s).tolist()

    return step


def use_compiled_step(plant) -> bool:
    """Give an Airship, Dora or B747Lateral its compiled `step` (and the airship its
    `specific_force_frd`), checked bit for bit on the model's check_cases(); True if in use."""
    if isinstance(plant, airship_model.Airship):
        fast, cases = AirshipFast(plant), airship_model.check_cases()
        slow = lambda t_s, x, u, dt_s: plant.specific_force_frd(plant.step(t_s, x, u, dt_s), u)  # noqa: E731
        if not checked(fast.after_step, slow, cases, "Airship step's specific force"):
            return False
        methods = {"step": fast.step, "specific_force_frd": fast.specific_force_frd}
        return swap_in(plant, methods, {"step": cases, "specific_force_frd": [c[1:3] for c in cases]})
    if isinstance(plant, dora_model.Dora):
        fast = {"step": rk4_over(DORA, dora_kernel.constants(plant))}
        return swap_in(plant, fast, {"step": dora_model.check_cases()})
    if isinstance(plant, b747_model.B747Lateral):
        k = b747_kernel.constants(plant)
        fast = {
            "step": lambda t_s, x, u, dt_s: rk4_b747(
                k, np.array(x, dtype=float), np.array(u, dtype=float), dt_s
            ).tolist()
        }
        return swap_in(plant, fast, {"step": b747_model.check_cases()})
    return False
