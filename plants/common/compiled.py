"""Loading a plant's numba-compiled physics kernel and checking it bit for bit.

A kernel module (plants/<plant>/kernel.py) imports numba, so it is imported only here, when a
vehicle's `use_compiled_physics()` asks (the CLI does, in a thread after the first HEARTBEAT,
when the run is unpaced or falls behind a fast pace: autopilot/sitl/runner.py). Its functions
do the same IEEE operations in the same order as the pure-Python plant (no fast-math), and
`checked` refuses a kernel whose results differ from the Python ones on a set of random cases,
so swapping it in mid-flight leaves the trajectory as it was. MAVSITL_JIT=0 keeps every
plant on its Python step (plants/copter/jit.py reads the same variable).
"""

from __future__ import annotations

import importlib
import os
import sys
import warnings
from collections.abc import Callable, Iterable


def allowed() -> bool:
    """Unless MAVSITL_JIT=0, a plant may swap its compiled step in."""
    return os.environ.get("MAVSITL_JIT", "") != "0"


def kernel(module: str):
    """The kernel module `module` (importing numba), or None where numba is missing or
    MAVSITL_JIT=0."""
    if not allowed():
        return None
    try:
        import numba  # noqa: F401
        from numba.core.errors import NumbaPerformanceWarning
    except ImportError:
        return None
    # The estimator kernels take the flight's own (strided) gain matrices on purpose: a
    # contiguous copy would send the products down another BLAS path and change the last bits.
    warnings.filterwarnings("ignore", message=r".*is faster on contiguous arrays", category=NumbaPerformanceWarning)
    return importlib.import_module(module)


def uniform_cases(x_box, u_box, n: int = 200, dt: float = 0.01, seed: int = 1) -> list[tuple]:
    """n cases (0, x, u, dt) with every state and input drawn uniformly in its (low, high)."""
    import random

    rng = random.Random(seed)
    return [(0.0, [rng.uniform(*r) for r in x_box], [rng.uniform(*r) for r in u_box], dt) for _ in range(n)]


def checked(fast: Callable, slow: Callable, cases: Iterable[tuple], name: str) -> bool:
    """True if fast(*case) == slow(*case) (as lists) on every case; else a warning."""
    for case in cases:
        if list(fast(*case)) != list(slow(*case)):
            print(f"warning: the compiled {name} differs from the Python one; not used", file=sys.stderr)
            return False
    return True


def swap_in(plant, fast: dict[str, Callable], cases: dict[str, list[tuple]]) -> bool:
    """Give `plant` the compiled versions `fast` of its methods: each is checked against the
    Python method on cases[name], and all are set (as instance attributes) only if every one
    agrees. True if they are in use."""
    if not all(checked(fast[n], getattr(plant, n), cases[n], f"{type(plant).__name__}.{n}") for n in cases):
        return False
    for n in cases:
        setattr(plant, n, fast[n])
    return True


def use_compiled_step(plant) -> bool:
    """Swap the plant's compiled physics in (plants/common/kernels.py) unless MAVSITL_JIT=0 or
    numba is missing; True if it is in use. Safe while the vehicle runs in another thread:
    both versions give the same bits, so the trajectory does not depend on when it happens."""
    if "step" in vars(plant):
        return True
    kern = kernel("plants.common.kernels")
    return kern is not None and kern.use_compiled_step(plant)
