"""The one mission item type: a row of a QGC WPL file, what the ground tools upload and download,
and what the vehicle's mission engine stores and flies (fence and rally points too).

The fields are MISSION_ITEM_INT's, with the position in degrees and metres (``lat_deg``,
``lon_deg``, ``alt_m``: MAVLink's and the file's x, y, z). Validation for flight lives with the
vehicle (``autopilot.mission.validate_item``); the file reader checks only the format.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

FRAME_GLOBAL_RELATIVE_ALT_INT = 6  # MAV_FRAME_GLOBAL_RELATIVE_ALT_INT (pinned in tests/unit/test_formats.py)


@dataclass(frozen=True)
class MissionItem:
    """One mission item: lat/lon in degrees (global frames), altitude in metres."""

    seq: int
    command: int
    frame: int = FRAME_GLOBAL_RELATIVE_ALT_INT
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    lat_deg: float = 0.0
    lon_deg: float = 0.0
    alt_m: float = 0.0
    current: int = 0
    autocontinue: int = 1

    # the ground tools' short names
    lat = property(lambda self: self.lat_deg)
    lon = property(lambda self: self.lon_deg)
    alt = property(lambda self: self.alt_m)

    @property
    def has_position(self) -> bool:
        """False for lat = lon = 0, MAVLink's "no position: use the current one"."""
        return not (self.lat_deg == 0.0 and self.lon_deg == 0.0)

    def with_seq(self, seq: int) -> MissionItem:
        """The same item at another place in the list."""
        return replace(self, seq=seq)
