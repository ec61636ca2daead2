"""The seed's observers (§4, digest §5.2-§5.5) as fixed-gain discrete predictors,
x+ = Ad x + Bd u + L (y - C x), run at the compass rate on held GPS fixes.

The gains come from the linearisation at heading 0 (design.py). Each step the position error
is rotated into the frame of the heading estimate, the linear update runs there with the local
position at zero and the heading taken relative to the reference heading (the design's 0: the
heading column of A carries the weathercock stiffness about the design wind), and the position
correction is rotated back. At heading 0 this is exactly the seed's linear observer; at other
headings it is the same observer turned with the vehicle, so missions may fly any direction.

Configurations (seed §6, `EST_TYPE` 1-3): 1 pole placement on (x, y, psi); 2 steady-state
Kalman on (x, y, psi); 3 pole placement, then a Kalman fed with the measured (x, y, psi) and
observer 1's (u, v, r) (the seed's Fig.2, digest §5.5)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from autopilot.frames import wrap_pi
from autopilot.vehicles.dora.design import DoraDesign


class HeadingFrameObserver:
    """One fixed-gain observer; `L` has 3 columns (x, y, psi) or 6 (plus u, v, r)."""

    def __init__(self, Ad: np.ndarray, Bd: np.ndarray, L: np.ndarray) -> None:
        self.Ad, self.Bd, self.L = Ad, Bd, L
        self.n_meas = L.shape[1]
        self.pos = [0.0, 0.0]
        self.psi = 0.0
        self.nu = np.zeros(3)
        self.dist = np.zeros(Ad.shape[0] - 6)  # force states (empty for the seed's 6)
        self._xl = np.zeros(Ad.shape[0])
        self.initialised = False

    def reset(self, x_m: float, y_m: float, psi_rad: float) -> None:
        self.pos = [x_m, y_m]
        self.psi = psi_rad
        self.nu = np.zeros(3)
        self.dist = np.zeros_like(self.dist)
        self.initialised = True

    def update(
        self, y: Sequence[float], u: Sequence[float], psi_ref: float = 0.0, bu: np.ndarray | None = None
    ) -> None:
        """y = (x, y, psi[, u, v, r]) measured this step; u = the thrust applied over it;
        psi_ref = the heading the model's heading column is taken about (the design's 0);
        bu = Bd @ u when the caller has it already (observers sharing Bd)."""
        if not all(map(math.isfinite, y)):
            y = [self.pos[0], self.pos[1], self.psi, *self.nu.tolist()][: self.n_meas]  # drop a bad sample
        if not self.initialised:
            self.reset(y[0], y[1], y[2])
        pos, psi = self.pos, self.psi
        c, s = math.cos(psi), math.sin(psi)
        dx, dy = y[0] - pos[0], y[1] - pos[1]
        innov = [c * dx + s * dy, -s * dx + c * dy, wrap_pi(y[2] - psi)]
        if self.n_meas == 6:
            nu = self.nu.tolist()
            innov += [y[3] - nu[0], y[4] - nu[1], y[5] - nu[2]]
        # the linear state (0, 0, dpsi, nu, dist), in a buffer kept between steps
        xl = self._xl
        xl[2] = wrap_pi(psi - psi_ref)
        xl[3:6] = self.nu
        xl[6:] = self.dist
        if bu is None:
            bu = self.Bd @ np.array(u, dtype=float)
        xn = self.Ad @ xl + bu + self.L @ np.array(innov)
        x0, x1, x2 = xn[:3].tolist()
        self.pos = [pos[0] + c * x0 - s * x1, pos[1] + s * x0 + c * x1]
        self.psi = wrap_pi(psi_ref + x2)
        self.nu = xn[3:6]
        self.dist = xn[6:]

    def state(self) -> tuple[float, float, float, float, float, float]:
        return (self.pos[0], self.pos[1], self.psi, *self.nu.tolist())


class DoraEstimator:
    """Configuration 1, 2 or 3 of the seed; `update` once per estimator step."""

    NAMES = {1: "pole placement", 2: "Kalman", 3: "pole placement + Kalman"}

    def __init__(self, d: DoraDesign, config: int) -> None:
        if config not in self.NAMES:
            raise ValueError(f"observer configuration must be 1, 2 or 3, got {config}")
        self.config = config
        self.first = HeadingFrameObserver(d.Ad, d.Bd, d.L_kf if config == 2 else d.L_pp)
        self.second = HeadingFrameObserver(d.Ad, d.Bd, d.L_kf6) if config == 3 else None
        self.fast = None  # observer_kernel.fast_update once checked: the same step, compiled

    @property
    def initialised(self) -> bool:
        return self.first.initialised

    def reset(self, x_m: float, y_m: float, psi_rad: float) -> None:
        self.first.reset(x_m, y_m, psi_rad)
        if self.second is not None:
            self.second.reset(x_m, y_m, psi_rad)

    def update(self, gps_xy: Sequence[float], psi_meas: float, u: Sequence[float], psi_ref: float = 0.0) -> None:
        y = (gps_xy[0], gps_xy[1], psi_meas)
        f, s = self.first, self.second
        if (
            self.fast is not None
            and f.initialised
            and (s is None or s.initialised)
            and all(map(math.isfinite, (*y, *f.nu.tolist())))
        ):
            self.fast(self, y, u, psi_ref)
            return
        n = self.first.nu.tolist()  # observer 1's (u, v, r) for this same step
        bu = self.first.Bd @ np.array(u, dtype=float)  # the same product for both (one Bd)
        self.first.update(y, u, psi_ref, bu)
        if self.second is not None:
            if not self.second.initialised:
                self.second.reset(*self.first.pos, self.first.psi)
            self.second.update((*y, *n), u, psi_ref, bu if self.second.Bd is self.first.Bd else None)

    def state(self) -> tuple[float, float, float, float, float, float]:
        return (self.second or self.first).state()

    @property
    def disturbance(self) -> np.ndarray:
        """Estimated body-axis accelerations (d_u, d_v, d_r) of the unmodelled forces."""
        return (self.second or self.first).dist
