"""Failsafes a GCS developer can test: GCS heartbeat loss and low battery, in simulated time.

`GcsMonitor` is fed the simulated time of every HEARTBEAT from the GCS whose sysid is
SYSID_MYGCS (the heartbeat service does that; other sysids neither feed nor mask it, as in
ArduPilot's GCS_MAVLINK::sysid_myggcs_seen). The loss is declared FS_GCS_TIMEOUT simulated
seconds after the last one, so the STATUSTEXT and the mode change land at the same simulated
time at any speedup. As in ArduPilot, a GCS never seen does not trip it.

A policy turns the vehicle's FS_ parameters into an action, one per vehicle family, with the
values ArduPilot documents (Parameters.cpp of ArduCopter, Blimp and ArduPlane):

- Copter FS_GCS_ENABLE: 1 RTL, 2 RTL unless in AUTO (then the mission goes on; ArduCopter
  before 4.0), 3 SmartRTL or RTL and 4 SmartRTL or LAND (no SmartRTL here: its fallback is
  taken and said so), 5 LAND.
- Blimp FS_GCS_ENABLE: 0 or 5 (LAND); 1..4 are refused, as Blimp lists only 0 and 5.
- Plane FS_GCS_ENABL: 1 heartbeat, 3 heartbeat while in AUTO; 2 (heartbeat or RADIO remrssi)
  is refused, there is no telemetry radio. Action FS_LONG_ACTN after FS_LONG_TIMEOUT: 0 RTL
  unless in AUTO, 1 RTL; 2 glide and 3 parachute are refused (no glide mode or parachute).

Battery (BATT_LOW_VOLT, BATT_LOW_TIMER, BATT_FS_LOW_ACT 0 none, 1 LAND, 2 RTL, 3 SmartRTL or
RTL, 4 SmartRTL or LAND): the voltage must stay below BATT_LOW_VOLT for BATT_LOW_TIMER
simulated seconds, once per flight. BATT_LOW_VOLT defaults to 0 (off) here, not ArduPilot's
10.5 V, so the existing long flights are not cut short by the battery model."""

from __future__ import annotations

from dataclasses import dataclass

from autopilot.params import ParamError, ParamSpec, int_spec

# MAV_SEVERITY
CRITICAL, WARNING, INFO = 2, 4, 6


class GcsMonitor:
    """Last SYSID_MYGCS heartbeat (sim us) and whether the failsafe is active; pure."""

    def __init__(self) -> None:
        self.last_heartbeat_us: int | None = None
        self.active = False

    def heartbeat(self, now_us: int) -> None:
        self.last_heartbeat_us = now_us

    def silent_s(self, now_us: int) -> float | None:
        if self.last_heartbeat_us is None:
            return None
        return (now_us - self.last_heartbeat_us) * 1e-6

    def lost(self, now_us: int, timeout_s: float) -> bool:
        s = self.silent_s(now_us)
        return s is not None and s > timeout_s

    def update(self, now_us: int, timeout_s: float, enabled: bool, flying: bool) -> str | None:
        """'trigger' on the first tick past the timeout (enabled, in the air), 'clear' when a
        heartbeat comes back, else None."""
        lost = self.lost(now_us, timeout_s)
        if self.active and not lost:
            self.active = False
            return "clear"
        if not self.active and lost and enabled and flying:
            self.active = True
            return "trigger"
        return None


@dataclass(frozen=True)
class Action:
    """What a failsafe asks for: a mode role (RTL, LAND), or None to carry on; the text."""

    role: str | None
    text: str


class CopterPolicy:
    """ArduCopter FS_GCS_ENABLE 1..5 and FS_GCS_TIMEOUT."""

    enable_param, timeout_param = "FS_GCS_ENABLE", "FS_GCS_TIMEOUT"

    @staticmethod
    def specs() -> list[ParamSpec]:
        return [
            int_spec(
                "FS_GCS_ENABLE",
                0,
                0,
                5,
                "GCS heartbeat loss: 0 off, 1 RTL, 2 RTL or continue in AUTO, 3 SmartRTL/RTL, 4 SmartRTL/LAND, 5 LAND",
            ),
            ParamSpec("FS_GCS_TIMEOUT", 5, 2, 120, "s", "GCS heartbeat timeout (simulated s)"),
        ]

    def check(self, name: str, value: float) -> None:
        pass

    def enabled(self, params, in_auto: bool) -> bool:
        return int(params[self.enable_param]) != 0

    def action(self, params, in_auto: bool) -> Action:
        v = int(params[self.enable_param])
        if v == 2 and in_auto:
            return Action(None, "GCS Failsafe: continuing the mission")
        if v in (1, 2):
            return Action("RTL", "GCS Failsafe: RTL")
        if v == 3:
            return Action("RTL", "GCS Failsafe: no SmartRTL, RTL")
        if v == 4:
            return Action("LAND", "GCS Failsafe: no SmartRTL, LAND")
        return Action("LAND", "GCS Failsafe: LAND")


class BlimpPolicy(CopterPolicy):
    """Blimp's FS_GCS_ENABLE: 0 off or 5 LAND."""

    def check(self, name: str, value: float) -> None:
        if name == "FS_GCS_ENABLE" and int(value) not in (0, 5):
            raise ParamError("Blimp FS_GCS_ENABLE: 0 or 5 (LAND)")  # fits a STATUSTEXT

    def action(self, params, in_auto: bool) -> Action:
        return Action("LAND", "GCS Failsafe: LAND")


class PlanePolicy:
    """ArduPlane FS_GCS_ENABL with FS_LONG_ACTN after FS_LONG_TIMEOUT."""

    enable_param, timeout_param = "FS_GCS_ENABL", "FS_LONG_TIMEOUT"

    @staticmethod
    def specs() -> list[ParamSpec]:
        return [
            int_spec("FS_GCS_ENABL", 0, 0, 3, "GCS heartbeat loss: 0 off, 1 on, 3 only in AUTO (2, remrssi, refused)"),
            int_spec("FS_LONG_ACTN", 0, 0, 3, "long failsafe: 0 RTL unless AUTO, 1 RTL (2 glide, 3 parachute refused)"),
            ParamSpec("FS_LONG_TIMEOUT", 5, 1, 300, "s", "long failsafe timeout (simulated s)"),
        ]

    def check(self, name: str, value: float) -> None:
        if name == "FS_GCS_ENABL" and int(value) == 2:
            raise ParamError("FS_GCS_ENABL 2: no remrssi here")  # no telemetry radio
        if name == "FS_LONG_ACTN" and int(value) in (2, 3):
            raise ParamError(f"FS_LONG_ACTN {int(value)}: no {'glide mode' if int(value) == 2 else 'parachute'}")

    def enabled(self, params, in_auto: bool) -> bool:
        v = int(params["FS_GCS_ENABL"])
        return v == 1 or (v == 3 and in_auto)

    def action(self, params, in_auto: bool) -> Action:
        if int(params["FS_LONG_ACTN"]) == 0 and in_auto:
            return Action(None, "GCS Failsafe: continuing the mission")
        return Action("RTL", "GCS Failsafe: RTL")


def battery_specs() -> list[ParamSpec]:
    return [
        ParamSpec("BATT_LOW_VOLT", 0.0, 0.0, 60.0, "V", "low battery voltage, 0 off"),
        ParamSpec("BATT_LOW_TIMER", 10, 0, 120, "s", "time below BATT_LOW_VOLT before the failsafe (sim s)"),
        int_spec("BATT_FS_LOW_ACT", 0, 0, 4, "low battery: 0 none, 1 LAND, 2 RTL, 3 SmartRTL/RTL, 4 SmartRTL/LAND"),
    ]


class BatteryMonitor:
    """BATT_LOW_VOLT for BATT_LOW_TIMER simulated seconds -> BATT_FS_LOW_ACT, once; pure."""

    def __init__(self) -> None:
        self.low_since_us: int | None = None
        self.triggered = False

    def update(self, now_us: int, voltage_v: float, params, flying: bool) -> Action | None:
        low_v = params["BATT_LOW_VOLT"]
        if self.triggered or low_v <= 0 or not flying or voltage_v >= low_v:
            self.low_since_us = None
            return None
        if self.low_since_us is None:
            self.low_since_us = now_us
        if (now_us - self.low_since_us) * 1e-6 < params["BATT_LOW_TIMER"]:
            return None
        self.triggered = True
        act = int(params["BATT_FS_LOW_ACT"])
        text = f"Battery failsafe: {voltage_v:.2f}V"
        if act == 0:
            return Action(None, text)
        return Action({1: "LAND", 2: "RTL", 3: "RTL", 4: "LAND"}[act], text)


def subscribe_checks(params, policy) -> None:
    """Refuse the FS_ values this vehicle family cannot honour (PARAM_SET keeps the old value)."""
    for name in ("FS_GCS_ENABLE", "FS_GCS_ENABL", "FS_LONG_ACTN"):
        if name in params:
            policy.check(name, params[name])
    params.subscribe("FS_", policy.check)


class Failsafes:
    """One per flight stack: `heartbeat(now_us)` from the heartbeat service, `run(stack)` each
    control step. The stack provides params, now_us, armed, landed, battery, in_auto(),
    set_role(name) -> (result, text), say(severity, text), and a LAND fallback `force_land()`."""

    def __init__(self, policy=None) -> None:
        self.policy = policy or CopterPolicy()
        self.gcs = GcsMonitor()
        self.battery = BatteryMonitor()

    def heartbeat(self, now_us: int) -> None:
        self.gcs.heartbeat(now_us)

    @property
    def active(self) -> bool:
        return self.gcs.active or self.battery.triggered

    def gcs_lost(self, now_us: int, params) -> bool:
        return self.gcs.lost(now_us, params[self.policy.timeout_param])

    def run(self, stack) -> bool:
        """Apply what is due this step; True if the mode was changed."""
        p, now = stack.params, stack.now_us
        flying = stack.armed and not stack.landed
        in_auto = stack.in_auto()
        ev = self.gcs.update(now, p[self.policy.timeout_param], self.policy.enabled(p, in_auto), flying)
        changed = False
        if ev == "trigger":
            changed |= self._apply(stack, self.policy.action(p, in_auto))
        elif ev == "clear":
            stack.say(INFO, "GCS Failsafe Cleared")
        if "BATT_LOW_VOLT" in p:
            act = self.battery.update(now, stack.battery.voltage_v, p, flying)
            if act is not None:
                changed |= self._apply(stack, act)
        return changed

    @staticmethod
    def _apply(stack, act: Action) -> bool:
        stack.say(CRITICAL, act.text)
        if act.role is None:
            return False
        res, text = stack.set_role(act.role)
        if res != 0:
            if act.role != "LAND" and stack.set_role("LAND")[0] == 0:
                return True
            stack.force_land()
        return True
