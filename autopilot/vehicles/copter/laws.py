"""The quadcopter's control laws from its parameters: the PID cascade's gains (ATC_*, PSC_*),
the LQR's weights and presets (LQR_*), and the switch between them (CTRL_TYPE) with a bumpless
transfer each way. The laws themselves are autopilot.control's."""

from __future__ import annotations

import math

import numpy as np

from autopilot.control.attitude import AttitudeGains, sqrt_controller
from autopilot.control.lqr import LqrDesignError
from autopilot.control.pid import PidGains
from autopilot.control.position import PositionGains
from autopilot.mixer import ROLL_PITCH_SCALE, YAW_SCALE
from autopilot.params import ParamError, ParamStore
from autopilot.stack import INFO, NOTICE
from autopilot.vehicles.copter.params import LQR_PRESETS, LQR_Q_NAMES, LQR_R_NAMES

GRAVITY = 9.80665


def attitude_gains(p: ParamStore) -> AttitudeGains:
    """ATC_* parameters to the attitude and rate controller's gains."""
    rad = math.radians
    return AttitudeGains(
        ang_p=(p["ATC_ANG_RLL_P"], p["ATC_ANG_PIT_P"], p["ATC_ANG_YAW_P"]),
        accel_max_rads2=(
            rad(p["ATC_ACCEL_R_MAX"] / 100),
            rad(p["ATC_ACCEL_P_MAX"] / 100),
            rad(p["ATC_ACCEL_Y_MAX"] / 100),
        ),
        rate_max_rads=(rad(p["ATC_RATE_RP_MAX"]), rad(p["ATC_RATE_RP_MAX"]), rad(p["ATC_RATE_Y_MAX"])),
        rate=tuple(PidGains.from_params(p.group(f"ATC_RAT_{ax}_")) for ax in ("RLL", "PIT", "YAW")),
    )


def position_gains(p: ParamStore) -> PositionGains:
    """PSC_*, ANGLE_MAX and MOT_THST_HOVER to the position controller's gains."""
    v = p.group("PSC_VELXY_")
    a = p.group("PSC_ACCZ_")
    # ArduCopter 4.x units: VELXY IMAX in cm/s^2; ACCZ maps cm/s^2 to 0.1 % throttle
    vel = PidGains(v["P"], v["I"], v["D"], v["FF"], v["IMAX"] / 100.0, v["FLTT"], v["FLTE"], v["FLTD"])
    acc = PidGains(
        a["P"] * 0.1, a["I"] * 0.1, a["D"] * 0.1, a["FF"] * 0.1, a["IMAX"] / 1000.0, a["FLTT"], a["FLTE"], a["FLTD"]
    )
    return PositionGains(
        pos_xy_p=p["PSC_POSXY_P"],
        vel_xy=vel,
        pos_z_p=p["PSC_POSZ_P"],
        vel_z_p=p["PSC_VELZ_P"],
        accel_z=acc,
        accel_xy_max_mps2=p["PSC_ACC_XY_MAX"] / 100.0,
        accel_z_max_mps2=5.0,
        angle_max_rad=math.radians(p["ANGLE_MAX"] / 100.0),
        hover_throttle=p["MOT_THST_HOVER"],
    )


class LawSwitch:
    """Which law flies (CTRL_TYPE 1 = LQR, 2 = seed 002's SFB-Fuzzy where they may, else the
    PID cascade), the LQR's redesign on an LQR_* change, and the hand-over between them."""

    def __init__(self, copter) -> None:
        self.c = copter
        self._bulk = False
        p = copter.params
        p.subscribe("ATC_", lambda n, v: copter.att.set_gains(attitude_gains(p)))
        p.subscribe("PSC_", lambda n, v: copter.pos.set_gains(position_gains(p)))
        p.subscribe("ANGLE_MAX", lambda n, v: copter.pos.set_gains(position_gains(p)))
        p.subscribe("MOT_THST_HOVER", lambda n, v: copter.pos.set_gains(position_gains(p)))
        p.subscribe("CTRL_TYPE", self._on_ctrl_type)
        p.subscribe("LQR_", self._on_lqr_param)

    def lqr_wanted(self) -> bool:
        """A state-feedback law (LQR, CTRL_TYPE 1, or SFB-Fuzzy, 2) flies the position-controlled
        modes; pilot-throttle flight (STABILIZE) and flight without a position stay on the PID cascade."""
        c = self.c
        return self.state_law() is not None and c.z_mode == "vel" and c.est.position_ok and not c.landed

    def state_law(self):
        """The state-feedback law CTRL_TYPE names (HoverLqr for 1, SfbFuzzy for 2), or None."""
        t = self.c.params["CTRL_TYPE"]
        return self.c.lqr if t == 1 else self.c.sfb if t == 2 else None

    def state_law_name(self) -> str:
        return "sfb" if self.c.params["CTRL_TYPE"] == 2 else "lqr"

    def _on_ctrl_type(self, name: str, value: float) -> None:
        if value == 1 and self.c.lqr is None:
            raise ParamError("CTRL_TYPE 1 (LQR) is not available: no LQR design for this vehicle")
        if value == 2 and self.c.sfb is None:
            raise ParamError("CTRL_TYPE 2 (SFB-Fuzzy) is not available: no design for this vehicle")
        names = {1: "LQR", 2: "SFB-Fuzzy (seed 002)"}
        self.c.say(NOTICE, f"Control law: {names.get(int(value), 'PID cascade')}")

    def _on_lqr_param(self, name: str, value: float) -> None:
        if self.c.lqr is None or self._bulk:
            return
        if name == "LQR_PRESET":
            self.apply_lqr_preset(int(value))
            return
        self.redesign_lqr()

    def lqr_weights(self) -> tuple[list[float], list[float]]:
        p = self.c.params
        return [p[n] for n in LQR_Q_NAMES], [p[n] for n in LQR_R_NAMES]

    def redesign_lqr(self) -> None:
        """Redesign from the LQR_Q_*/LQR_R_* parameters; a refused design raises ParamError
        (the parameter store then restores the old value) and the old gains stay."""
        q, r = self.lqr_weights()
        try:
            d = self.c.lqr.redesign(q, r)
        except LqrDesignError as exc:
            raise ParamError(f"LQR design refused: {exc}") from None
        self.c.say(INFO, f"LQR redesigned, slowest pole |z| {max(abs(d.poles)):.4f}")

    def apply_lqr_preset(self, preset: int) -> None:
        """Set the LQR_Q_*/LQR_R_* weights of preset 1..n and redesign; all or nothing."""
        if preset == 0:
            return
        params = self.c.params
        q, r = LQR_PRESETS[preset]
        old = self.lqr_weights()
        self._bulk = True
        try:
            for n, v in zip(LQR_Q_NAMES + LQR_R_NAMES, list(q) + list(r)):
                params.set(n, v, save=False)
        finally:
            self._bulk = False
        try:
            self.redesign_lqr()
        except ParamError:
            self._bulk = True
            for n, v in zip(LQR_Q_NAMES + LQR_R_NAMES, old[0] + old[1]):
                params.set(n, v, save=False)
            self._bulk = False
            raise

    def enter_lqr(self) -> None:
        """Bumpless PID -> LQR: the LQR integrators take over what the cascade was giving.
        The SFB-Fuzzy law has no integrators to seed: it starts from its own output."""
        c = self.c
        if self.state_law_name() == "sfb":
            c.law = "sfb"
            return
        if c.law == "pid":
            c.lqr.seed(c.est, c.pos_target_ned, c.vel_ref, c.yaw_t, c.outputs, c.acc_ref)
        else:
            c.lqr.reset()
        c.law = "lqr"

    def enter_pid(self) -> None:
        """Bumpless LQR -> PID: rate, vertical-acceleration and velocity integrators seeded
        from the motor outputs and lean the LQR left behind."""
        c = self.c
        came_from, c.law = c.law, "pid"
        out = c.outputs
        if came_from not in ("lqr", "sfb"):
            return
        mixer = c.mixer
        M = np.column_stack(
            [
                np.ones(len(out)),
                ROLL_PITCH_SCALE * np.array(mixer.rf),
                ROLL_PITCH_SCALE * np.array(mixer.pf),
                YAW_SCALE * np.array(mixer.yf),
            ]
        )
        thr, roll, pitch, yaw = np.linalg.lstsq(M, np.array(out), rcond=None)[0]
        for pid, v in zip(c.att.rate_pids, (roll, pitch, yaw)):
            pid.reset_filter()
            pid.set_integrator(float(v))
        e = c.est
        g = c.pos.gains
        tilt = math.cos(e.euler_rad[0]) * math.cos(e.euler_rad[1])
        # vertical: the acceleration PID's integrator takes the collective, less its P term
        a_t = g.vel_z_p * (c.vd_target - e.vel_ned_mps[2])
        c.pos.reset_z(float(thr) * tilt - g.accel_z.p * (-a_t + e.accel_ned_mps2[2]))
        # horizontal: the velocity PIDs' integrators take the acceleration of the present lean,
        # less the P term they will add for the present velocity error
        r, p, y = e.euler_rad
        a_fwd, a_right = -math.tan(p) * GRAVITY, math.tan(r) * GRAVITY / max(math.cos(p), 0.5)
        an = a_fwd * math.cos(y) - a_right * math.sin(y)
        ae = a_fwd * math.sin(y) + a_right * math.cos(y)
        t = c.pos_target_ned
        dn, de = t[0] - e.pos_ned_m[0], t[1] - e.pos_ned_m[1]
        dist = math.hypot(dn, de)
        v = sqrt_controller(dist, g.pos_xy_p, g.accel_xy_max_mps2) if dist > 1e-6 else 0.0
        vt = (
            c.vel_ref[0] + (v * dn / dist if dist > 1e-6 else 0.0),
            c.vel_ref[1] + (v * de / dist if dist > 1e-6 else 0.0),
        )
        for pid, a, vti, vi in (
            (c.pos.vel_pid_n, an, vt[0], e.vel_ned_mps[0]),
            (c.pos.vel_pid_e, ae, vt[1], e.vel_ned_mps[1]),
        ):
            pid.reset_filter()
            pid.set_integrator(a - g.vel_xy.p * (vti - vi))
        c.roll_t, c.pitch_t = r, p
