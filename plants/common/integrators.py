"""Fixed-step integrators over plain Python float lists (faster than numpy at this size)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

Derivatives = Callable[[float, Sequence[float], Sequence[float]], list[float]]


def rk4_step(f: Derivatives, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
    """One classic Runge-Kutta 4 step of dx/dt = f(t, x, u) with u held over the step."""
    h2 = 0.5 * dt_s
    k1 = f(t_s, x, u)
    k2 = f(t_s + h2, [xi + h2 * ki for xi, ki in zip(x, k1)], u)
    k3 = f(t_s + h2, [xi + h2 * ki for xi, ki in zip(x, k2)], u)
    k4 = f(t_s + dt_s, [xi + dt_s * ki for xi, ki in zip(x, k3)], u)
    h6 = dt_s / 6.0
    return [xi + h6 * (a + 2.0 * b + 2.0 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]


def euler_step(f: Derivatives, t_s: float, x: Sequence[float], u: Sequence[float], dt_s: float) -> list[float]:
    """One explicit Euler step; used only to show RK4's order in tests."""
    return [xi + dt_s * ki for xi, ki in zip(x, f(t_s, x, u))]
