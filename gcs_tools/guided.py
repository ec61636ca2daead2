"""GUIDED-mode building blocks: set mode, arm when ready, take off and climb."""

from __future__ import annotations

import time
from collections.abc import Callable

from gcs_tools.connect import (
    RETRYABLE_RESULTS,
    VehicleLink,
    enum_name,
    mavlink,
)
from gcs_tools.errors import CommandRefusedError, FlightError, OverallTimeoutError

Output = Callable[[str], None] | None
ARM_RETRY_PERIOD_S = 0.5  # wall seconds; short, since at speedup N every wall second is N sim seconds
FINAL_REFUSAL = "final refusal"


def _say(out: Output, text: str) -> None:
    if out is not None:
        out(text)


def set_mode(link: VehicleLink, custom_mode: int, name: str) -> None:
    """DO_SET_MODE that must be ACCEPTED (any refusal is final here)."""
    link.command(
        mavlink.MAV_CMD_DO_SET_MODE,
        (mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, custom_mode),
        what=f"mode change to {name}",
    )


def wait_armed_state(link: VehicleLink, armed: bool, timeout: float) -> bool:
    """Wait until the vehicle HEARTBEAT shows ``armed``; True if it did."""
    end = time.monotonic() + timeout
    while link.armed != armed:
        remaining = end - time.monotonic()
        if remaining <= 0:
            return False
        link.recv("HEARTBEAT", timeout=remaining, condition=link.is_vehicle_heartbeat)
    return True


def _retryable(result: int | None, command: int, what: str) -> str:
    """Why ``what`` did not succeed, if worth retrying; raises on a final refusal."""
    if result is None:
        return f"no COMMAND_ACK for {what}"
    name = enum_name("MAV_RESULT", result)
    if result in RETRYABLE_RESULTS:
        return f"{what} refused: {name}"
    raise CommandRefusedError(command, result, f"{what} refused ({FINAL_REFUSAL}): {name}")


def arm_when_ready(
    link: VehicleLink, *, out: Output = None, period: float = ARM_RETRY_PERIOD_S, mode: str | None = None
) -> int:
    """Set ``mode`` (default: the vehicle's guided mode, GUIDED or a Blimp's LOITER) and arm,
    retrying every ``period`` s until the vehicle accepts.

    FAILED / TEMPORARILY_REJECTED answers (pre-arm checks not yet passing) are
    retried until the link deadline; other refusals raise CommandRefusedError.
    Returns the number of arming attempts.
    """
    attempts = 0
    why = "no answer"
    name = mode or link.guided_mode
    try:
        while not link.armed:
            attempts += 1
            next_try = time.monotonic() + period
            result = link.set_mode_command(link.mode_number(name), ack_timeout=1.0, attempts=1)
            if result != mavlink.MAV_RESULT_ACCEPTED:
                why = _retryable(result, mavlink.MAV_CMD_DO_SET_MODE, f"mode change to {name}")
            else:
                result = link.command_long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,), ack_timeout=1.0, attempts=1)
                if result != mavlink.MAV_RESULT_ACCEPTED:
                    why = _retryable(result, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, "arming")
                elif wait_armed_state(link, True, timeout=period):
                    break
                else:
                    why = "arming accepted but HEARTBEAT never showed armed"
            _say(out, f"not ready to arm ({why}); retrying")
            while not link.armed and time.monotonic() < next_try:
                link.recv(timeout=next_try - time.monotonic())
    except OverallTimeoutError as exc:
        text = link_last_text(link)
        detail = f"{why}; last vehicle message: {text}" if text else why
        raise OverallTimeoutError(f"{exc}: vehicle never became ready to arm ({detail})") from None
    return attempts


def wait_gps_fix(link: VehicleLink, *, out: Output = None, quiet_s: float = 5.0) -> bool:
    """Wait for a 3D fix in GPS_RAW_INT, as one waits for GPS lock before AUTO; True once seen.

    Gives up (False, the vehicle will judge) if no GPS_RAW_INT at all arrives for ``quiet_s``
    wall seconds; otherwise waits until the link deadline.
    """
    last = link.last.get("GPS_RAW_INT")
    if last is not None and last.fix_type >= mavlink.GPS_FIX_TYPE_3D_FIX:
        return True
    said = False
    while True:
        msg = link.recv("GPS_RAW_INT", timeout=quiet_s)
        if msg is None:
            return False
        if msg.fix_type >= mavlink.GPS_FIX_TYPE_3D_FIX:
            return True
        if not said:
            _say(out, f"waiting for a 3D GPS fix ({enum_name('GPS_FIX_TYPE', msg.fix_type)})")
            said = True


def link_last_text(link: VehicleLink) -> str:
    msg = link.last.get("STATUSTEXT")
    return msg.text if msg is not None else ""


def takeoff(link: VehicleLink, altitude: float, *, out: Output = None) -> None:
    """NAV_TAKEOFF to ``altitude`` m; any refusal is final."""
    if altitude <= 0:
        raise ValueError(f"takeoff altitude must be positive, got {altitude:g}")
    _say(out, f"taking off to {altitude:.1f} m")
    try:
        link.command(mavlink.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, 0, 0, 0, altitude), what="takeoff")
    except CommandRefusedError as exc:
        # On a lossy link an earlier try may have been carried out and its ack lost; the retry
        # is then refused because the vehicle is already climbing, which is what was asked.
        if exc.result != mavlink.MAV_RESULT_FAILED or not _left_the_ground(link):
            raise
        _say(out, "takeoff: an earlier try was carried out (its COMMAND_ACK was lost)")


def _left_the_ground(link: VehicleLink, wait_s: float = 2.0) -> bool:
    end = time.monotonic() + wait_s
    while time.monotonic() < end:
        if link.armed and not on_ground(link):
            return True
        link.recv(("EXTENDED_SYS_STATE", "GLOBAL_POSITION_INT"), timeout=0.2)
    return link.armed and not on_ground(link)


def wait_altitude(link: VehicleLink, altitude: float, *, out: Output = None) -> float:
    """Wait for GLOBAL_POSITION_INT.relative_alt >= ``altitude``; returns it.

    Raises FlightError if the vehicle disarms meanwhile.
    """
    while True:
        msg = link.recv(("GLOBAL_POSITION_INT", "HEARTBEAT"), timeout=0.5)
        if not link.armed:
            raise FlightError(
                f"vehicle disarmed while climbing to {altitude:.1f} m"
                + (f" ({link_last_text(link)})" if link_last_text(link) else "")
            )
        if msg is not None and msg.get_type() == "GLOBAL_POSITION_INT":
            alt = msg.relative_alt / 1000.0
            if alt >= altitude:
                return alt


def on_ground(link: VehicleLink) -> bool:
    """Best guess whether the vehicle is landed (EXTENDED_SYS_STATE, else altitude)."""
    state = link.landed_state
    if state not in (None, mavlink.MAV_LANDED_STATE_UNDEFINED):
        return state == mavlink.MAV_LANDED_STATE_ON_GROUND
    alt = link.relative_alt_m
    return alt is None or alt < 0.5
