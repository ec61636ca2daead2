"""The seed 000 control laws as pure objects: longitudinal state and reference in, actuator
commands (thrust per motor N, vectoring deg, elevator deg) out. Vectoring is not a control
input of either law (seed §3.2): it is held at the value the caller gives.

PID (seed §3.2.1, digest §6.1): two non-cascaded loops,
    elevator_deg = de_trim + (180/pi) * PID(h_ref - h)       (gains act in rad, +de climbs)
    thrust_n     = T_trim + PI(u_ref - u)
The D term is Kd (h_dot_ref - h_dot) with h_dot = u sin(theta) - w cos(theta) from the state:
the derivative of the error without differencing a sampled altitude (which, on the 25 Hz
navigation filter's steps, spikes the elevator by tens of degrees).
The seed states neither unit nor sign. Digest §5.4/§11 (a): in steady state +de gives +h_dot
(the nose-down moment first, then the slow w-theta mode), and only "rad, +de to climb" makes
the printed gains follow the ramp as the seed describes; the other three choices diverge or
crawl (tests hold the divergence of the opposite sign).

LQR (seed §2.3.2, §3.2.2, App. C): u = u_trim - K (x - x_ref), K from the trim linearisation
with inputs [T, de], Q = diag(1, 1, 10, 10, 1, 1000), R = diag(0.1, 10) (text; App. C's
R11 = 0.01 is the "code" preset), x_ref = [u_trim, w_trim, theta_trim, 0, x_e_ref, h_ref].
The seed's "modification for the nonlinear model" is undescribed (digest §10 item 15). Ours:
deviation variables about trim, saturation at the actuator limits, and for x_e (weighted 1 in
the seed's Q, so regulated against something) two readings, `xe_mode`:
  1 (default) x_e_ref is a virtual point on the trim trajectory, starting where the airship is
    when the law (re)starts and moving at the trim ground speed: the LQR keeps station with
    it (the vehicle limits the error to +-xe_err_max_m, the study does not). This reading
    gives the seed's "smooth but slow" LQR (the x_e-coupled closed-loop pair -0.177 +- 0.172i
    settles it, docs/airship.md);
  0 x_e_ref = x_e: no along-track feedback (a pure speed hold; settles in a few seconds).
Designed by the shared `autopilot.control.lqr.design` (discrete, zero-order hold at the
control rate).
On a shaped reference (LongTarget.shaped: the vehicle's LOITER shaper gives its climb rate and
acceleration) the LQR gets, with the same K, a state reference and input feed-forward
consistent with the linear model (climb_ff.py) and x_e anti-windup while the thrust is on a
limit; raw references (the seed's ramps, missions) keep the level x_ref above."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from autopilot.control.lqr import LqrController, LqrDesign, design
from autopilot.control.lti import LinearModel
from autopilot.control.pid import Pid, PidGains
from autopilot.vehicles.airship.climb_ff import ClimbFeedForward, climb_feed_forward

R2D = 180.0 / math.pi

# seed §3.2.1 (L542-556): altitude -> elevator PID, speed -> thrust PI
SEED_ALT_PID = PidGains(p=0.1752, i=0.0001113, d=0.6897, imax=0.35)  # imax in rad of elevator
SEED_SPD_PI = PidGains(p=1.9943, i=0.82755, d=0.0, imax=8.0)  # imax in N per motor
# seed §3.2.2 (L558-572) and App. C (L807-844)
SEED_LQR_Q = (1.0, 1.0, 10.0, 10.0, 1.0, 1000.0)
SEED_LQR_R_TEXT = (0.1, 10.0)
SEED_LQR_R_CODE = (0.01, 10.0)
XE_INDEX = 4
XE_ERR_MAX_M = 20.0  # the vehicle's limit on the station-keeping error (ours; the study: none)


@dataclass(slots=True)
class LongState:
    """What the laws fly on (from the estimator): body velocities, pitch, pitch rate,
    along-track position and altitude above home. LongState, LongTarget and LongCommand are
    built at every control tick: treat them as immutable (nothing writes to one); they are
    slots dataclasses, not frozen ones, as autopilot.estimation.Estimate, for speed."""

    u_mps: float
    w_mps: float
    theta_rad: float
    q_rads: float
    xe_m: float
    h_m: float

    def vector(self) -> np.ndarray:
        return np.array([self.u_mps, self.w_mps, self.theta_rad, self.q_rads, self.xe_m, self.h_m])


@dataclass(slots=True)
class LongTarget:
    speed_mps: float  # along the body X axis (the seed's speed loop flies u)
    alt_m: float  # above home
    climb_mps: float = 0.0  # the reference's rate of change (the D term's h_dot_ref)
    # a shaped reference's own climb rate and acceleration (the LQR's reference feed-forward,
    # climb_ff.py); None: a raw reference, flown as the seed's LQR flies it
    shaped: tuple[float, float] | None = None


@dataclass(frozen=True)
class ActuatorLimits:
    thrust_min_n: float
    thrust_max_n: float
    elevator_max_deg: float

    def clip(self, thrust_n: float, elevator_deg: float) -> tuple[float, float]:
        return (
            min(max(thrust_n, self.thrust_min_n), self.thrust_max_n),
            min(max(elevator_deg, -self.elevator_max_deg), self.elevator_max_deg),
        )


@dataclass(slots=True)
class LongCommand:
    thrust_n: float
    mu_deg: float
    elevator_deg: float


@dataclass(frozen=True)
class TrimPoint:
    """The operating point both laws are written about (from the plant's trim)."""

    x: tuple[float, ...]
    thrust_n: float
    mu_deg: float
    elevator_deg: float


class SeedPidLaw:
    """The seed's PID pair. `update(state, target, mu_deg, dt)` -> LongCommand."""

    name = "PID"

    def __init__(
        self,
        trim: TrimPoint,
        limits: ActuatorLimits,
        alt: PidGains = SEED_ALT_PID,
        speed: PidGains = SEED_SPD_PI,
        elevator_sign: float = 1.0,
    ) -> None:
        self.trim = trim
        self.limits = limits
        self.kd = alt.d
        self.alt = Pid(_no_d(alt))
        self.speed = Pid(speed)
        self.elevator_sign = elevator_sign
        self._sat_alt = False
        self._sat_spd = False

    def set_gains(self, alt: PidGains, speed: PidGains) -> None:
        self.kd = alt.d
        self.alt.set_gains(_no_d(alt))
        self.speed.set_gains(speed)

    def reset(self) -> None:
        self.alt.reset()
        self.speed.reset()

    def update(self, s: LongState, tgt: LongTarget, mu_deg: float, dt_s: float) -> LongCommand:
        hdot = s.u_mps * math.sin(s.theta_rad) - s.w_mps * math.cos(s.theta_rad)
        a = self.alt.update(tgt.alt_m, s.h_m, dt_s, limit=self._sat_alt) + self.kd * (tgt.climb_mps - hdot)
        v = self.speed.update(tgt.speed_mps, s.u_mps, dt_s, limit=self._sat_spd)
        de = self.trim.elevator_deg + self.elevator_sign * R2D * a
        t = self.trim.thrust_n + v
        tc, dec = self.limits.clip(t, de)
        self._sat_alt = dec != de
        self._sat_spd = tc != t
        return LongCommand(tc, mu_deg, dec)


def _no_d(g: PidGains) -> PidGains:
    return PidGains(p=g.p, i=g.i, d=0.0, ff=g.ff, imax=g.imax, fltt_hz=g.fltt_hz, flte_hz=g.flte_hz)


def lqr_model(sys) -> LinearModel:
    """The seed's B_lqr = [B(:,1), B(:,3)]: thrust and elevator, vectoring held (App. C)."""
    B = np.asarray(sys.B)
    cols = [list(sys.input_labels).index("thrust_n"), list(sys.input_labels).index("elevator_deg")]
    return LinearModel.of(
        sys.A,
        B[:, cols],
        sys.C,
        np.zeros((sys.noutputs, 2)),
        states=list(sys.state_labels),
        inputs=["thrust_n", "elevator_deg"],
        outputs=list(sys.output_labels),
        name="airship_lqr",
    )


class SeedLqrLaw:
    """The seed's LQR. `update(state, target, mu_deg, dt)` -> LongCommand. Raises
    autopilot.control.lqr.LqrDesignError at construction or `redesign` for bad weights."""

    name = "LQR"

    def __init__(
        self,
        sys,
        trim: TrimPoint,
        limits: ActuatorLimits,
        dt_s: float,
        Q: Sequence[float] = SEED_LQR_Q,
        R: Sequence[float] = SEED_LQR_R_TEXT,
        xe_mode: int = 1,
        xe_err_max_m: float = XE_ERR_MAX_M,
    ) -> None:
        self.model = lqr_model(sys)
        self.ref_ff = True  # feed a shaped reference forward (LQR_REF_FF); raw ones never
        self._climb_ff: ClimbFeedForward | None = None  # from the model on first use
        self._xe_last: float | None = None
        self.xe_mode = xe_mode
        self.xe_ref: float | None = None
        self.xe_err_max_m = xe_err_max_m
        self.trim = trim
        self.limits = limits
        self.dt_s = dt_s
        self.design: LqrDesign = design(self.model, Q, R, dt_s)
        self.ctrl = LqrController(
            self.design,
            (trim.thrust_n, trim.elevator_deg),
            (limits.thrust_min_n, -limits.elevator_max_deg),
            (limits.thrust_max_n, limits.elevator_max_deg),
        )

    def redesign(self, Q: Sequence[float], R: Sequence[float]) -> LqrDesign:
        d = design(self.model, Q, R, self.dt_s)
        self.design = d
        self.ctrl.set_design(d)
        return d

    def climb_ff(self) -> ClimbFeedForward:
        """The reference feed-forward of the seed's linear model (computed on first use)."""
        if self._climb_ff is None:
            self._climb_ff = climb_feed_forward(self.model.A, self.model.B)
        return self._climb_ff

    def shaped_jerk_max(self) -> float:
        """The jerk limit a shaped altitude reference needs for this law (climb_ff.py); never
        below 0.01 m/s^3 (ASHIP_ALT_JERK's floor), even with a thrust limit under trim."""
        margin = min(self.trim.thrust_n - self.limits.thrust_min_n, self.limits.thrust_max_n - self.trim.thrust_n)
        j = self.climb_ff().jerk_max(float(np.asarray(self.model.B)[3, 0]), max(margin, 0.0))
        return max(float(j), 0.01)

    def reset(self) -> None:
        """Restart: the virtual along-track point starts again where the airship is."""
        self.ctrl.reset()
        self.xe_ref = self._xe_last = None

    def update(self, s: LongState, tgt: LongTarget, mu_deg: float, dt_s: float) -> LongCommand:
        x = s.vector()
        ref = np.array(self.trim.x, dtype=float)
        k = tgt.speed_mps / self.trim.x[0]  # same angle of attack at another speed
        ref[0] = tgt.speed_mps
        ref[1] = self.trim.x[1] * k
        shaped = tgt.shaped is not None and self.ref_ff
        dx = u_ff = None
        if shaped:
            dx, u_ff = self.climb_ff().reference(*tgt.shaped)
        if self.xe_mode == 1:
            th = self.trim.x[2]
            if self.xe_ref is None:
                self.xe_ref = s.xe_m
            elif shaped and self.ctrl.saturated[0] and self._xe_last is not None:
                # anti-windup: the along-track error is the integral of the speed error;
                # while the thrust is on a limit it is held (the point moves with the airship)
                self.xe_ref += s.xe_m - self._xe_last
            else:
                self.xe_ref += k * (self.trim.x[0] * math.cos(th) + self.trim.x[1] * math.sin(th)) * dt_s
                if shaped:  # the point flies the reference's own ground speed
                    self.xe_ref += _ground_speed_change(self.trim.x, dx) * dt_s
            self._xe_last = s.xe_m
            err = min(max(s.xe_m - self.xe_ref, -self.xe_err_max_m), self.xe_err_max_m)
            ref[XE_INDEX] = s.xe_m - err
        else:
            ref[XE_INDEX] = x[XE_INDEX]
        ref[5] = tgt.alt_m
        if dx is not None:
            ref += dx
        u = self.ctrl.update(x - ref, np.zeros(0), u_ff)
        return LongCommand(float(u[0]), mu_deg, float(u[1]))


def _ground_speed_change(x_trim: Sequence[float], dx: np.ndarray) -> float:
    """The change of ground speed (u cos theta + w sin theta) from x_trim to x_trim + dx,
    computed exactly: the linear model has no first-order term in theta (a 1 m/s climb
    covers ground about 0.08 m/s slower)."""
    u, w, th = x_trim[0] + dx[0], x_trim[1] + dx[1], x_trim[2] + dx[2]
    u0, w0, th0 = x_trim[0], x_trim[1], x_trim[2]
    return u * math.cos(th) + w * math.sin(th) - (u0 * math.cos(th0) + w0 * math.sin(th0))
