"""A PID that behaves like ArduPilot's AC_PID: target, error and derivative low-pass filters,
an integrator clamped to IMAX that may only shrink while the output stage is saturated, a
NaN guard and a reset that re-seeds the filters on the next call."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PidGains:
    p: float
    i: float = 0.0
    d: float = 0.0
    ff: float = 0.0
    imax: float = 0.0
    fltt_hz: float = 0.0
    flte_hz: float = 0.0
    fltd_hz: float = 0.0

    @classmethod
    def from_params(cls, values: dict[str, float]) -> PidGains:
        """From a ParamStore.group(prefix) of an AC_PID block (P, I, D, FF, IMAX, FLT*)."""
        return cls(
            p=values["P"],
            i=values["I"],
            d=values["D"],
            ff=values.get("FF", 0.0),
            imax=values["IMAX"],
            fltt_hz=values.get("FLTT", 0.0),
            flte_hz=values.get("FLTE", 0.0),
            fltd_hz=values.get("FLTD", 0.0),
        )


def lowpass_alpha(cutoff_hz: float, dt_s: float) -> float:
    """First-order filter blend factor; 1 (no filtering) when the cut-off is 0."""
    if cutoff_hz <= 0.0 or dt_s <= 0.0:
        return 1.0
    rc = 1.0 / (2.0 * math.pi * cutoff_hz)
    return dt_s / (dt_s + rc)


class Pid:
    """Scalar PID; `update` returns P + I + D (add `ff()` for feed-forward, as AC_PID callers do)."""

    def __init__(self, gains: PidGains) -> None:
        self.gains = gains
        self.integrator = 0.0
        self.target = 0.0
        self.error = 0.0
        self.derivative = 0.0
        self.p_term = 0.0
        self.d_term = 0.0
        self._reset_filter = True
        self.nan_rejects = 0
        self._alpha_dt = -1.0
        self._alphas = (1.0, 1.0, 1.0)

    def set_gains(self, gains: PidGains) -> None:
        self.gains = gains
        self._alpha_dt = -1.0
        if abs(self.integrator) > gains.imax:
            self.integrator = math.copysign(gains.imax, self.integrator)

    def reset(self) -> None:
        """Zero the integrator and re-seed the filters on the next update."""
        self.integrator = 0.0
        self._reset_filter = True

    def reset_filter(self) -> None:
        self._reset_filter = True

    def set_integrator(self, value: float) -> None:
        g = self.gains.imax
        self.integrator = max(-g, min(g, value))

    def update(self, target: float, measurement: float, dt_s: float, limit: bool = False) -> float:
        """One step. `limit` tells that the output stage saturated in the direction that
        the integrator would push; then the integrator may only move towards zero."""
        if not (math.isfinite(target) and math.isfinite(measurement)) or dt_s <= 0.0:
            self.nan_rejects += 1
            return 0.0
        g = self.gains
        if self._reset_filter:
            self._reset_filter = False
            self.target = target
            self.error = target - measurement
            self.derivative = 0.0
        else:
            if dt_s != self._alpha_dt:
                self._alpha_dt = dt_s
                self._alphas = (
                    lowpass_alpha(g.fltt_hz, dt_s),
                    lowpass_alpha(g.flte_hz, dt_s),
                    lowpass_alpha(g.fltd_hz, dt_s),
                )
            at, ae, ad = self._alphas
            self.target += at * (target - self.target)
            prev = self.error
            self.error += ae * ((self.target - measurement) - self.error)
            d = (self.error - prev) / dt_s
            self.derivative += ad * (d - self.derivative)
        e = self.error
        if g.i != 0.0:
            if not limit or (self.integrator > 0.0 and e < 0.0) or (self.integrator < 0.0 and e > 0.0):
                self.integrator += g.i * e * dt_s
                if self.integrator > g.imax:
                    self.integrator = g.imax
                elif self.integrator < -g.imax:
                    self.integrator = -g.imax
        else:
            self.integrator = 0.0
        self.p_term = g.p * e
        self.d_term = g.d * self.derivative
        return self.p_term + self.integrator + self.d_term

    def ff(self) -> float:
        return self.gains.ff * self.target
