"""QGC WPL 110 mission files (the format MAVProxy and QGroundControl write).

Line 1 is ``QGC WPL 110``; every further line is one item with 12 tab-separated
fields ``seq current frame command p1 p2 p3 p4 x(lat) y(lon) z(alt) autocontinue``.
Item 0 is the home position, as ArduPilot stores it.

Rows are :class:`formats.mission_item.MissionItem`, the type the vehicle's mission engine and
the ground tools use too (x, y, z are its ``lat_deg``, ``lon_deg``, ``alt_m``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path

from formats.errors import WaypointFileError
from formats.mission_item import MissionItem
from formats.numbers import format_fixed

HEADER = "QGC WPL 110"
FIELD_NAMES = (
    "seq",
    "current",
    "frame",
    "command",
    "param1",
    "param2",
    "param3",
    "param4",
    "x",
    "y",
    "z",
    "autocontinue",
)
_ITEM_FIELD = {"x": "lat_deg", "y": "lon_deg", "z": "alt_m"}  # the file's column -> the item's field
_INT_FIELDS = {"seq", "current", "frame", "command", "autocontinue"}
_INT_LIMITS = {
    "seq": (0, 65535),
    "current": (0, 1),
    "frame": (0, 255),
    "command": (0, 65535),
    "autocontinue": (0, 1),
}

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3


def to_line(item: MissionItem) -> str:
    """The item as one tab-separated WPL line (no newline)."""
    fields = [
        str(item.seq),
        str(item.current),
        str(item.frame),
        str(item.command),
        format_fixed(item.param1, 8),
        format_fixed(item.param2, 8),
        format_fixed(item.param3, 8),
        format_fixed(item.param4, 8),
        format_fixed(item.lat_deg, 8),
        format_fixed(item.lon_deg, 8),
        format_fixed(item.alt_m, 6),
        str(item.autocontinue),
    ]
    return "\t".join(fields)


# Float-position frames in files (MAV_FRAME_GLOBAL, _RELATIVE_ALT, _TERRAIN_ALT) -> the *_INT
# frames MISSION_ITEM_INT carries (pinned to pymavlink's constants in tests/unit/test_formats.py).
FILE_TO_INT_FRAME = {0: 5, 3: 6, 10: 11}


def int_fields(item: MissionItem) -> dict:
    """The item as MISSION_ITEM_INT's fields (no target ids, no mission type): the frame as its
    _INT twin, x and y in 1e-7 degrees."""
    return dict(
        seq=item.seq,
        frame=FILE_TO_INT_FRAME.get(item.frame, item.frame),
        command=item.command,
        current=item.current,
        autocontinue=item.autocontinue,
        param1=item.param1,
        param2=item.param2,
        param3=item.param3,
        param4=item.param4,
        x=int(round(item.lat_deg * 1e7)),
        y=int(round(item.lon_deg * 1e7)),
        z=item.alt_m,
    )


def _parse_int(text: str, name: str, path: str, lineno: int) -> int:
    try:
        value = int(text)
    except ValueError:
        try:
            as_float = float(text)
        except ValueError:
            as_float = math.nan
        if not (math.isfinite(as_float) and as_float.is_integer()):
            raise WaypointFileError(
                f"field {name} must be an integer, got {text!r}", path=path, lineno=lineno
            ) from None
        value = int(as_float)
    low, high = _INT_LIMITS[name]
    if not low <= value <= high:
        raise WaypointFileError(f"field {name} must be in {low}..{high}, got {value}", path=path, lineno=lineno)
    return value


def _parse_float(text: str, name: str, path: str, lineno: int) -> float:
    try:
        value = float(text)
    except ValueError:
        raise WaypointFileError(f"field {name} must be a number, got {text!r}", path=path, lineno=lineno) from None
    if not math.isfinite(value):
        raise WaypointFileError(f"field {name} must be finite, got {text!r}", path=path, lineno=lineno)
    return value


def parse_line(line: str, *, path: str = "<string>", lineno: int = 0) -> MissionItem:
    """Parse one item line (tabs or other whitespace between the 12 fields)."""
    fields = line.split()
    if len(fields) != len(FIELD_NAMES):
        raise WaypointFileError(f"expected {len(FIELD_NAMES)} fields, got {len(fields)}", path=path, lineno=lineno)
    values = {}
    for name, text in zip(FIELD_NAMES, fields):
        if name in _INT_FIELDS:
            values[name] = _parse_int(text, name, path, lineno)
        else:
            values[name] = _parse_float(text, name, path, lineno)
    return MissionItem(**{_ITEM_FIELD.get(name, name): value for name, value in values.items()})


def parse_wpl(text: str, *, path: str = "<string>") -> list[MissionItem]:
    """Parse QGC WPL 110 text; blank lines are ignored, seq must count up from 0."""
    lines = text.splitlines()
    if not lines or lines[0].lstrip("\ufeff").strip() != HEADER:
        got = lines[0].strip() if lines else ""
        raise WaypointFileError(f"expected header {HEADER!r}, got {got!r}", path=path, lineno=1)
    items: list[MissionItem] = []
    for lineno, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        item = parse_line(line, path=path, lineno=lineno)
        if item.seq != len(items):
            raise WaypointFileError(f"expected seq {len(items)}, got {item.seq}", path=path, lineno=lineno)
        items.append(item)
    return items


def read_text(path: str | Path, error: type[Exception]) -> str:
    """The file as UTF-8 text; `error` (a format error class taking path=) if it is not text."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"not a text file: {exc}", path=str(path)) from exc


def load_wpl(path: str | Path) -> list[MissionItem]:
    """Read a QGC WPL 110 file; raises WaypointFileError or OSError."""
    return parse_wpl(read_text(path, WaypointFileError), path=str(path))


def check_sequence(items: Sequence[MissionItem]) -> None:
    """Raise ValueError unless items[i].seq == i for every item."""
    for index, item in enumerate(items):
        if item.seq != index:
            raise ValueError(f"item {index} has seq {item.seq}; seq must count up from 0")


def format_wpl(items: Iterable[MissionItem]) -> str:
    """QGC WPL 110 text for ``items`` (newline-terminated)."""
    items = list(items)
    check_sequence(items)
    return "\n".join([HEADER, *(to_line(item) for item in items)]) + "\n"


def save_wpl(path: str | Path, items: Iterable[MissionItem]) -> None:
    """Write ``items`` as a QGC WPL 110 file."""
    Path(path).write_text(format_wpl(items), encoding="utf-8")


def takeoff_altitude(items: Sequence[MissionItem]) -> float | None:
    """Altitude above home of the first NAV_TAKEOFF item, or None if there is none.

    Relative frames give z directly; absolute frames subtract the home (item 0)
    altitude.
    """
    for item in items[1:] if items else ():
        if item.command != MAV_CMD_NAV_TAKEOFF:
            continue
        if item.frame in (MAV_FRAME_GLOBAL, 5) and items:
            return item.alt_m - items[0].alt_m
        return item.alt_m
    return None
