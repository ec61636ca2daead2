"""Mission types 1 (geofence) and 2 (rally points) as MissionStores of the mission service:
the same upload/download state machine as the flight plan, kept by the vehicle's Geofencing
(autopilot.fence_rally). A fence upload is checked item by item and again as a whole when it
completes (a polygon cut short is refused with MAV_MISSION_INVALID and the old fence stays)."""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot import geofence as gf
from autopilot import mission as mi
from autopilot import rally as ry

m = mavlink2


class _GeofencingStore:
    """The MissionStore interface of autopilot.mavlink.services.mission (duck-typed, so that
    the mission service may import this module) over one of Geofencing's item lists: KIND
    names it (`<KIND>_items`, `set_<KIND>_items`)."""

    KIND = ""
    VALIDATE = None  # raises MissionItemError for an item the list cannot hold

    def __init__(self, geofencing) -> None:
        self.g = geofencing

    def current(self) -> int:
        return -1

    def items(self) -> list[mi.MissionItem]:
        return list(getattr(self.g, f"{self.KIND}_items"))

    def validate(self, item: mi.MissionItem) -> None:
        type(self).VALIDATE(item)

    def commit(self, items: list[mi.MissionItem]) -> str:
        return getattr(self.g, f"set_{self.KIND}_items")(items)

    def clear(self) -> tuple[int, str | None]:
        getattr(self.g, f"set_{self.KIND}_items")([])
        return m.MAV_MISSION_ACCEPTED, None


class FenceStore(_GeofencingStore):
    KIND = "fence"
    mission_type = m.MAV_MISSION_TYPE_FENCE
    max_items = gf.MAX_FENCE_ITEMS
    VALIDATE = gf.validate_fence_item


class RallyStore(_GeofencingStore):
    KIND = "rally"
    mission_type = m.MAV_MISSION_TYPE_RALLY
    max_items = ry.MAX_RALLY_POINTS
    VALIDATE = ry.validate_rally_item


def stores_for(vehicle) -> list:
    """The fence and rally stores of a vehicle that has a Geofencing (`vehicle.geofencing`)."""
    g = getattr(vehicle, "geofencing", None)
    return [] if g is None else [FenceStore(g), RallyStore(g)]
