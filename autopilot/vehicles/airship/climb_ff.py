"""Reference feed-forward for the seed LQR when the altitude reference is a shaped trajectory
(position, climb rate and vertical acceleration from `guidance.KinematicShaper`).

The seed's LQR regulates about a level trim, x_ref = [u, w, theta_trim, 0, x_e, h_ref]. A
reference climbing at v m/s is then inconsistent with the model: the seed's linear model
(eq. 3.1) climbs steadily at v only with the nose up by about 8.7 deg per m/s and the elevator
about 1.1 deg up (thrust almost unchanged, weight = buoyancy), so the law has to build an
altitude error large enough to overcome its own pitch and speed weights. It does that by
speeding up (thrust is cheap in R), and when the reference stops climbing the airship is fast
and pitched up and climbs on by a metre and more, with the thrust cut to zero.

Here the reference is made consistent with the seed's linear model (Franklin-Powell's N_x,
N_u feed-forward for a ramp): for a climb rate v, the steady state of A dx + B du = [0, 0, 0,
0, *, v] with the speed held (du_u = 0) and q = 0 gives dx(v) = N_x v and du(v) = N_u v; the
reference's acceleration a adds the pitch rate that moves theta along with it (q_ref =
N_theta a) and the inputs that the u, w, q rows then ask for (least squares on B). The LQR
gains are the seed's, untouched; only x_ref and the feed-forward input change, and only when
the vehicle's shaper supplies the trajectory (the raw ramps of the seed's study keep the
seed's reference)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# the seed's state order (laws.LongState.vector): u, w, theta, q, x_e, h
U, W, TH, Q, XE, H = range(6)
_ROWS = (U, W, Q, H)  # u_dot = w_dot = q_dot = 0, h_dot = v (theta_dot = q = 0 holds by itself)
# the share of the smaller thrust margin about trim the reference's own pitching may ask; the
# rest is the feedback's (0.5 ends the steep ramp of tests/integration/test_airship_alt_shaping.py
# 0.42 m over, 0.4 0.27 m)
JERK_SHARE = 0.4


@dataclass(frozen=True)
class ClimbFeedForward:
    """Per unit climb rate (m/s) and unit vertical acceleration (m/s^2): the state reference
    change (6) and the input feed-forward (thrust N, elevator deg)."""

    nx: np.ndarray  # state change per m/s of climb
    nu: np.ndarray  # input change per m/s of climb
    ax: np.ndarray  # state change per m/s^2 (the pitch rate that moves theta_ref)
    au: np.ndarray  # input change per m/s^2

    def jerk_max(self, pitch_per_thrust: float, thrust_margin_n: float, share: float = JERK_SHARE) -> float:
        """The jerk (m/s^3) at which the reference's own pitch acceleration, N_theta * jerk,
        asks for `share` of the thrust margin: the seed's K pitches with the thrust (about
        9 N per degree of pitch error), so a faster pitch reference only saturates it."""
        return share * thrust_margin_n * abs(pitch_per_thrust) / abs(self.nx[TH])

    def reference(self, climb_mps: float, accel_mps2: float) -> tuple[np.ndarray, np.ndarray]:
        """(state reference change, input feed-forward) for a reference at this climb rate
        and acceleration."""
        return self.nx * climb_mps + self.ax * accel_mps2, self.nu * climb_mps + self.au * accel_mps2


def climb_feed_forward(A: np.ndarray, B: np.ndarray) -> ClimbFeedForward:
    """N_x, N_u from the linear model x_dot = A dx + B du (states as laws.LongState, inputs
    [thrust N, elevator deg]): solve the rows u_dot, w_dot, q_dot = 0 and h_dot = 1 for
    (w, theta, thrust, elevator). Then the acceleration part: theta_ref changes at
    N_theta a, so q_ref = N_theta a, and the inputs du_a make the u, w rows' rates those of
    the reference (N_u a, N_w a) with the extra q_ref (least squares over u, w, q rows)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    M = np.column_stack([A[:, W], A[:, TH], B[:, 0], B[:, 1]])[list(_ROWS)]
    rhs = np.zeros(len(_ROWS))
    rhs[-1] = 1.0
    w, th, dt, de = np.linalg.solve(M, rhs)
    nx = np.zeros(6)
    nx[W], nx[TH] = w, th
    nu = np.array([dt, de])
    ax = np.zeros(6)
    ax[Q] = th
    rows = [U, W, Q]
    # the rates of u, w, q the reference has per unit acceleration (q_dot would need the
    # jerk: 0, left to the feedback), less what the extra pitch rate drives by itself
    want = nx[rows] - A[rows] @ ax
    au = np.linalg.lstsq(B[rows], want, rcond=None)[0]
    return ClimbFeedForward(nx, nu, ax, au)
