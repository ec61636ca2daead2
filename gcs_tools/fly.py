"""fly-mission: upload, arm in GUIDED, take off, run AUTO until landed and disarmed. A vehicle
that is not a multirotor (airship, plane) is armed where it is and flown in AUTO without a
takeoff, until it has landed and disarmed or reports the mission complete.

The mission is uploaded completely (the vehicle commits it only then) before anything is
armed, so a failed upload leaves the vehicle on the ground with its previous mission. If the
flight fails after arming (link lost, deadline, a command never acknowledged), the vehicle is
made safe before the error is raised: disarmed if still on the ground, else RTL (LAND where
there is no RTL); the error's exit code is then the command's (3 link, 4 deadline, 1 other)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from formats.wpl import MissionItem, takeoff_altitude
from gcs_tools.connect import (
    Message,
    VehicleLink,
    command_name,
    enum_name,
    mavlink,
    mode_name,
)
from gcs_tools.errors import FlightError, GcsError
from gcs_tools.guided import arm_when_ready, on_ground, set_mode, takeoff, wait_altitude, wait_gps_fix
from gcs_tools.mission import upload_mission
from gcs_tools.track import TRACK_CSV_COLUMNS, TrackRecorder, load_track_csv, recording_track

Output = Callable[[str], None] | None

DEFAULT_TAKEOFF_ALT_M = 10.0
TAKEOFF_FRACTION = 0.9
LANDED_CONFIRM_S = 3.0

__all__ = [
    "TRACK_CSV_COLUMNS",
    "FlightResult",
    "fly_mission",
    "load_track_csv",
    "resolve_takeoff_alt",
]


@dataclass
class FlightResult:
    """What fly_mission observed; returned on success."""

    items_uploaded: int
    takeoff_alt_m: float
    reached: list[int] = field(default_factory=list)
    max_alt_m: float = 0.0
    wall_s: float = 0.0
    track_rows: int = 0


class _Progress:
    """Hook printing STATUSTEXT, mode changes and mission progress."""

    def __init__(self, link: VehicleLink, items: Sequence[MissionItem], out: Output):
        self.link = link
        self.items = items
        self.out = out
        self.mode: str | None = mode_name(link.heartbeat) if link.heartbeat else None
        self.current: int | None = None
        self.reached: list[int] = []
        self.report_mission = False
        self.max_alt = 0.0

    def say(self, text: str) -> None:
        if self.out is not None:
            self.out(text)

    def describe(self, seq: int) -> str:
        if 0 <= seq < len(self.items):
            return command_name(self.items[seq].command)
        return "?"

    def __call__(self, msg: Message) -> None:
        mtype = msg.get_type()
        if mtype == "STATUSTEXT":
            self.say(f"vehicle: {msg.text}")
        elif mtype == "HEARTBEAT" and self.link.is_vehicle_heartbeat(msg):
            name = mode_name(msg)
            if name != self.mode:
                if self.mode is not None:
                    self.say(f"mode {name}")
                self.mode = name
        elif mtype == "GLOBAL_POSITION_INT":
            self.max_alt = max(self.max_alt, msg.relative_alt / 1000.0)
        elif mtype == "MISSION_CURRENT" and self.report_mission:
            if msg.seq != self.current:
                self.current = msg.seq
                total = len(self.items) - 1
                self.say(f"mission: current item {msg.seq}/{total} ({self.describe(msg.seq)})")
        elif mtype == "MISSION_ITEM_REACHED" and self.report_mission:
            if not self.reached or self.reached[-1] != msg.seq:
                self.reached.append(msg.seq)
                self.say(f"mission: reached item {msg.seq} ({self.describe(msg.seq)})")


def resolve_takeoff_alt(items: Sequence[MissionItem], takeoff_alt: float | None) -> float:
    """--takeoff-alt, else the file's first NAV_TAKEOFF altitude, else 10 m."""
    if takeoff_alt is not None:
        alt = takeoff_alt
    else:
        alt = takeoff_altitude(items)
        if alt is None or alt <= 0:
            alt = DEFAULT_TAKEOFF_ALT_M
    if alt <= 0:
        raise ValueError(f"takeoff altitude must be positive, got {alt:g}")
    return float(alt)


def fly_mission(
    link: VehicleLink,
    items: Sequence[MissionItem],
    *,
    takeoff_alt: float | None = None,
    track_csv: str | Path | None = None,
    out: Output = None,
) -> FlightResult:
    """Fly ``items`` on a connected link; returns FlightResult once landed and disarmed.

    Raises CommandRefusedError (final refusal), LinkLostError,
    OverallTimeoutError (link deadline), MissionError or FlightError.
    """
    if len(items) < 2:
        raise ValueError("mission needs home (item 0) and at least one item")
    alt = resolve_takeoff_alt(items, takeoff_alt)
    started = time.monotonic()
    progress = _Progress(link, items, out)
    link.add_hook(progress)
    try:
        with recording_track(link, track_csv) as recorder:
            try:
                return _fly(link, items, alt, progress, recorder, started)
            except GcsError as exc:
                make_safe(link, progress.say, exc)
                raise
    finally:
        link.remove_hook(progress)


SAFE_DEADLINE_S = 20.0


def make_safe(link: VehicleLink, say: Callable[[str], None], why: Exception) -> str:
    """After a failed flight: disarm on the ground, else RTL (or LAND); returns what was done.
    Runs under its own SAFE_DEADLINE_S, since the flight's deadline may be what ran out."""
    if not link.armed:
        return "nothing to do (disarmed)"
    link.set_deadline(SAFE_DEADLINE_S, what="making the vehicle safe")
    try:
        if on_ground(link):
            done = (
                "disarmed"
                if link.command_long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (0,)) == 0
                else "disarm not acknowledged"
            )
        else:
            table = link.mode_table_name()
            name = next((n for n in ("RTL", "LAND") if _has_mode(link, n)), None)
            if name is None:
                done = f"no RTL or LAND mode on {table}"
            elif link.set_mode_command(link.mode_number(name)) == mavlink.MAV_RESULT_ACCEPTED:
                done = f"switched to {name}"
            else:
                done = f"{name} not acknowledged"
    except GcsError as exc:
        done = f"could not reach the vehicle ({exc}); its own failsafe must act"
    finally:
        link.set_deadline(None)
    say(f"flight failed ({why}); vehicle made safe: {done}")
    return done


def _has_mode(link: VehicleLink, name: str) -> bool:
    try:
        link.mode_number(name)
        return True
    except GcsError:
        return False


def _fly(
    link: VehicleLink,
    items: Sequence[MissionItem],
    alt: float,
    progress: _Progress,
    recorder: TrackRecorder | None,
    started: float,
) -> FlightResult:
    """The flight itself, with hooks installed (see fly_mission)."""
    progress.say("requesting streams")
    link.request_streams()
    upload_mission(link, items)
    progress.say(f"uploaded {len(items)} items (home + {len(items) - 1})")

    copter = link.is_copter
    guided = link.mode_number(link.guided_mode)
    already_flying = link.armed and not on_ground(link)
    if not link.armed:
        progress.say("waiting for the vehicle to be ready to arm")
        attempts = arm_when_ready(link, out=progress.say)
        progress.say(f"armed (attempt {attempts})")
    elif copter and not already_flying and link.custom_mode != guided:
        set_mode(link, guided, link.guided_mode)
    if not copter:
        progress.say(f"{link.mode_table_name()}: no takeoff, starting the mission where it is")
        wait_gps_fix(link, out=progress.say)  # AUTO needs position; a vehicle just started may lack it
    elif already_flying:
        progress.say("vehicle already armed and flying; skipping takeoff")
    else:
        takeoff(link, alt, out=progress.say)
        reached = wait_altitude(link, TAKEOFF_FRACTION * alt)
        progress.say(f"at {reached:.1f} m; starting mission")

    progress.report_mission = True
    set_mode(link, link.mode_number("AUTO"), "AUTO")
    link.command(mavlink.MAV_CMD_MISSION_START, (0, 0), what="mission start")
    progress.say("mission started")
    if copter:
        _wait_landed_disarmed(link, progress)
        how = "landed and disarmed"
    else:
        how = _wait_complete_or_landed(link, progress, len(items) - 1)
    wall = time.monotonic() - started
    progress.say(f"{how} after {wall:.1f} s")
    return FlightResult(
        items_uploaded=len(items),
        takeoff_alt_m=alt,
        reached=list(progress.reached),
        max_alt_m=progress.max_alt,
        wall_s=wall,
        track_rows=recorder.rows if recorder else 0,
    )


def _wait_complete_or_landed(link: VehicleLink, progress: _Progress, last_seq: int) -> str:
    """Non-multirotors: return once the mission is complete (MISSION_CURRENT says so, or the
    last item was reached) or the vehicle has landed and disarmed."""
    while True:
        msg = link.recv(("HEARTBEAT", "MISSION_CURRENT", "MISSION_ITEM_REACHED", "EXTENDED_SYS_STATE"), timeout=0.5)
        if progress.reached and progress.reached[-1] >= last_seq:
            return f"mission complete (item {last_seq} reached)"
        if (
            msg is not None
            and msg.get_type() == "MISSION_CURRENT"
            and getattr(msg, "mission_state", 0) == mavlink.MISSION_STATE_COMPLETE
        ):
            return "mission complete"
        if not link.armed and on_ground(link):
            return "landed and disarmed"


def _wait_landed_disarmed(link: VehicleLink, progress: _Progress) -> None:
    """Return once the vehicle is disarmed on the ground; FlightError if in the air."""
    while link.armed:
        link.recv(("HEARTBEAT", "EXTENDED_SYS_STATE"), timeout=0.5)
    if link.landed_state is None or on_ground(link):
        return
    # Disarmed but EXTENDED_SYS_STATE still says airborne: give it time to catch up.
    end = time.monotonic() + LANDED_CONFIRM_S
    while time.monotonic() < end:
        link.recv("EXTENDED_SYS_STATE", timeout=end - time.monotonic())
        if on_ground(link):
            return
        if link.armed:
            progress.say("vehicle re-armed")
            return _wait_landed_disarmed(link, progress)
    raise FlightError(f"vehicle disarmed while not landed ({enum_name('MAV_LANDED_STATE', link.landed_state)})")
