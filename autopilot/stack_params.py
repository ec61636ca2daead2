"""The parameter rows every flight stack starts its table with: identity, arming, RC override,
the GCS failsafe of the vehicle family and the battery (re-exported by autopilot.stack)."""

from __future__ import annotations

from autopilot.failsafe import CopterPolicy, battery_specs
from autopilot.params import ParamSpec, int_spec


def identity_params(ctrl_doc: str = "control law: 0 cascaded PID, 1 LQR", ctrl_max: int = 1) -> list[ParamSpec]:
    """SYSID_THISMAV, SYSID_MYGCS and CTRL_TYPE: the head of every vehicle's table."""
    return [
        int_spec("SYSID_THISMAV", 1, 1, 255, "MAVLink system id of this vehicle"),
        int_spec("SYSID_MYGCS", 255, 1, 255, "system id of the ground station"),
        int_spec("CTRL_TYPE", 0, 0, ctrl_max, ctrl_doc),
    ]


def gcs_params(battery_mah: float = 5000, failsafe=CopterPolicy) -> list[ParamSpec]:
    """Arming checks, RC override, the GCS failsafe of the vehicle family (failsafe.py), battery
    capacity and battery failsafe: read by the base class and the MAVLink services."""
    return [
        int_spec("ARMING_CHECK", 1, 0, 1, "1 run pre-arm checks, 0 skip them"),
        ParamSpec("RC_OVERRIDE_TIME", 3.0, -1.0, 120.0, "s", "RC override timeout (sim s), -1 never"),
        *failsafe.specs(),
        ParamSpec("BATT_CAPACITY", battery_mah, 100, 1e7, "mAh", "battery capacity"),
        *battery_specs(),
        int_spec("SYSID_ENFORCE", 0, 0, 1, "1: only SYSID_MYGCS may send commands and writes (mavlink/access.py)"),
    ]
