"""The 747's lateral controller: the parameter store and the model (A, B) in, surface
commands out. Gains are designed once here (python-control `place` / `lqr`), and again only
when a design parameter changes."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from autopilot.control.pid import PidGains
from autopilot.params import ParamError, ParamStore
from autopilot.vehicles.b747 import design
from autopilot.vehicles.b747.laws import CascadeGains, LateralState, Observer, PidCascade, ReferenceModel, StateFeedback
from autopilot.vehicles.b747.params import CTRL_PID, CTRL_PP

DESIGN_PREFIXES = ("CTRL_TYPE", "B7_", "RLL", "YAW_")


class LateralController:
    """`update(measured, r_ref, dt)` -> (aileron, rudder) in rad. `measured` is the sensor-built
    [v, p, r, phi]; with B7_OBSERVER = 1 the state-feedback laws use the observer's estimate
    from measured [v, r] instead (p and phi then come from the model only)."""

    def __init__(self, params: ParamStore, A, B, u_max: Sequence[float], dt: float) -> None:
        self.params = params
        self.A = np.asarray(A, float)
        self.B = np.asarray(B, float)
        self.u_max = tuple(u_max)
        self.dt = dt
        self.trim = design.turn_trim(self.A, self.B)
        self.last_u = (0.0, 0.0)
        self._observer: Observer | None = None
        self._feedback: StateFeedback | None = None
        self._sf_active = False  # a state-feedback law flew the last tick
        self.fast = None  # law_kernel.fast_update once checked: the same tick, compiled
        self.check_fast = None  # law_kernel.checked once the kernel is in use (redesigns)
        self.cascade = PidCascade(self._cascade_gains(), self.u_max)
        self.redesign()
        params.subscribe("", self._on_param)

    # -- design ---------------------------------------------------------------------------
    def _on_param(self, name: str, _value: float) -> None:
        if name.startswith(DESIGN_PREFIXES):
            try:
                self.redesign()
            except design.DesignError as exc:
                raise ParamError(f"{name}: {exc}") from None

    def _cascade_gains(self) -> CascadeGains:
        p = self.params
        return CascadeGains(
            p["RLL2SRV_TCONST"],
            math.radians(p["RLL_RATE_MAX"]),
            PidGains.from_params(p.group("RLL_RATE_")),
            PidGains.from_params(p.group("YAW_RATE_")),
            p["YAW_SLIP_GAIN"],
        )

    def poles(self) -> list[complex]:
        p = self.params
        return design.handling_poles(p["B7_PP_ROLL"], p["B7_PP_DR_WN"], p["B7_PP_DR_ZETA"], p["B7_PP_SPIRAL"])

    def redesign(self) -> None:
        """Gains for the current parameters; raises design.DesignError (the old gains stay)."""
        p = self.params
        kind = int(p["CTRL_TYPE"])
        C = design.C_VR
        if kind == CTRL_PP:
            if int(p["B7_PP_GAIN"]) == 1:
                K = np.array(design.SEED_EQ44_K_PP, dtype=float)
            else:
                K = design.place_gain(self.A, self.B, self.poles())
            L = design.observer_place_gain(self.A, C, [p["B7_PP_OBS_MUL"] * z for z in self.poles()])
        else:
            K = design.lqr_gain(
                self.A,
                self.B,
                np.diag([p["B7_LQR_QV"], p["B7_LQR_QP"], p["B7_LQR_QR"], p["B7_LQR_QPHI"]]),
                p["B7_LQR_R"] * np.eye(2),
            )
            L = design.observer_lqr_gain(
                self.A,
                C,
                np.diag([p["B7_OBS_QV"], p["B7_OBS_QP"], p["B7_OBS_QR"], p["B7_OBS_QPHI"]]),
                p["B7_OBS_R"] * np.eye(2),
            )
        F, G = design.discrete_observer(self.A, self.B, C, L, self.dt)
        if np.max(np.abs(np.linalg.eigvals(F))) >= 1.0:
            raise design.DesignError("observer not stable at the control rate")
        xhat = self._observer.xhat if self._observer is not None else None
        reference = None
        if p["B7_REF_WN"] > 0.0:
            reference = ReferenceModel(
                design.roll_reference(self.A, self.B),
                self.trim,
                p["B7_REF_WN"],
                math.radians(p["B7_REF_PMAX"]),
                math.radians(p["B7_REF_ACC"]),
                self.dt,
            )
            old = self._feedback.reference if self._feedback is not None else None
            if old is not None:
                reference.phi, reference.p, reference.r = old.phi, old.p, old.r
        self.K, self.L = K, L
        self._feedback = StateFeedback(K, self.trim, self.u_max, reference)
        self._observer = Observer(F, G)
        if xhat is not None:
            self._observer.reset(xhat)
        self.cascade.set_gains(self._cascade_gains())
        if self.check_fast is not None:
            self.fast = self.check_fast(self)

    # -- running --------------------------------------------------------------------------
    @property
    def kind(self) -> int:
        return int(self.params["CTRL_TYPE"])

    @property
    def uses_observer(self) -> bool:
        return self.kind != CTRL_PID and int(self.params["B7_OBSERVER"]) == 1

    def use_compiled(self, kernel) -> bool:
        """Fly the state-feedback ticks through `kernel` (law_kernel.py, loaded by the caller)
        if it agrees with the Python tick on these gains, and check it again at each redesign.
        True if in use."""
        fast = kernel.checked(self)
        if fast is None:
            return False
        self.check_fast = lambda ctl: kernel.checked(ctl, 50)
        self.fast = fast
        return True

    def reset(self, measured: LateralState) -> None:
        """Start the observer at the measured state and re-seed the PIDs (mode or law change)."""
        self._observer.reset(measured.vector())
        self.cascade.reset()
        self._sf_active = False  # the reference model restarts from the state

    def estimate(self) -> LateralState:
        return self._observer.estimate()

    def phi_for_rate(self, r_ref: float) -> float:
        return self.trim.phi_per_r * r_ref

    def rate_for_phi(self, phi_ref: float) -> float:
        return phi_ref / self.trim.phi_per_r

    def observe_only(self, measured: LateralState, u: tuple[float, float]) -> None:
        """Run the observer on surfaces set by someone else (MANUAL)."""
        self._observer.update(u, (measured.v_mps, measured.r_rads))
        self.last_u = u

    def update(self, measured: LateralState, r_ref: float, dt: float) -> tuple[float, float]:
        if self.kind == CTRL_PID:
            u = self.cascade.update(measured, self.phi_for_rate(r_ref), r_ref, dt)
            self._sf_active = False
        else:
            estimated = int(self.params["B7_OBSERVER"]) == 1  # uses_observer, the kind known
            if self.fast is not None and self._sf_active:  # the tick and the observer's step,
                # on the estimate as the observer holds it (the values estimate() would copy)
                self.last_u = u = self.fast(self, None if estimated else measured, r_ref, measured)
                return u
            x = self._observer.estimate() if estimated else measured
            if not self._sf_active and self._feedback.reference is not None:
                self._feedback.reference.reset(x)
            self._sf_active = True
            if self.fast is not None:
                self.last_u = u = self.fast(self, x, r_ref, measured)
                return u
            u = self._feedback.update(x, r_ref)
        # the observer runs every tick, whichever law flies, so a switch finds it converged
        self._observer.update(u, (measured.v_mps, measured.r_rads))
        self.last_u = u
        return u
