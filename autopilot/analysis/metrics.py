"""Step-response metrics on uniformly or non-uniformly sampled signals.

Ours beside python-control's step_info, which assumes a step from 0 and raises IndexError on
a response that never reaches 90 % (ours takes y0 and reports nan); on the same step the two
agree (tests/unit/test_formats.py)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class StepMetrics:
    """Rise time, overshoot, settling time and final value of one step response."""

    rise_s: float  # 10 % -> 90 % of the step
    overshoot_pct: float
    settling_s: float  # last entry into the +-band around the final value
    final: float


def step_metrics(t: Sequence[float], y: Sequence[float], y0: float, y_final: float, band: float = 0.05) -> StepMetrics:
    """Metrics of y(t) for a step from y0 to y_final applied at t[0]."""
    step = y_final - y0
    if step == 0 or len(t) != len(y) or not t:
        raise ValueError("need a non-zero step and equal-length samples")
    frac = [(yi - y0) / step for yi in y]
    t10 = next((ti for ti, f in zip(t, frac) if f >= 0.1), math.nan)
    t90 = next((ti for ti, f in zip(t, frac) if f >= 0.9), math.nan)
    over = max(0.0, (max(frac) - 1.0) * 100.0)
    last_out = -1
    for i, f in enumerate(frac):
        if abs(f - 1.0) > band:
            last_out = i
    if last_out == len(t) - 1:
        settle = math.nan  # never settled within the record
    else:
        settle = t[last_out + 1] if last_out >= 0 else t[0]
    return StepMetrics(t90 - t10, over, settle - t[0], y[-1])
