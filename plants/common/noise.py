"""Unit normal draws taken from a generator a block at a time.

numpy's Generator fills an array draw by draw, so `standard_normal(n)` gives the same values
in the same order as n calls of `standard_normal()` (or n/2 of `standard_normal(2)`): a
sensor that reads its noise from a NormalBlock sees the numbers it would have drawn one call
at a time, for a fraction of a numpy call each. The generator must be the block's alone
(the sensors' are: one per model, from SimVehicleBase.rngs); a block draws ahead of use, so
another reader of the same generator would see other numbers than before.
"""

from __future__ import annotations

import numpy as np


class NormalBlock:
    """take(n) -> the next n unit normals of `rng` as floats (drawn `size` at a time)."""

    def __init__(self, rng: np.random.Generator, size: int = 256) -> None:
        self.rng, self.size = rng, size
        self._buf: list[float] = []
        self._i = 0  # nothing is drawn before the first take

    def take(self, n: int) -> list[float]:
        i, buf = self._i, self._buf
        if i + n > len(buf):
            buf = self._buf = buf[i:] + self.rng.standard_normal(max(self.size, n)).tolist()
            i = 0
        self._i = i + n
        return buf[i : i + n]

    def one(self) -> float:
        i, buf = self._i, self._buf
        if i >= len(buf):
            buf = self._buf = self.rng.standard_normal(self.size).tolist()
            i = 0
        self._i = i + 1
        return buf[i]
