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


class FenceStore:
    """The MissionStore interface of autopilot.mavlink.services.mission (duck-typed, so that
    the mission service may import this module)."""

    mission_type = m.MAV_MISSION_TYPE_FENCE
    max_items = gf.MAX_FENCE_ITEMS

    def __init__(self, geofencing) -> None:
        self.g = geofencing

    def current(self) -> int:
        return -1

    def items(self) -> list[mi.MissionItem]:
        return list(self.g.fence_items)

    def validate(self, item: mi.MissionItem) -> None:
        gf.validate_fence_item(item)

    def commit(self, items: list[mi.MissionItem]) -> str:
        return self.g.set_fence_items(items)

    def clear(self) -> tuple[int, str | None]:
        self.g.set_fence_items([])
        return m.MAV_MISSION_ACCEPTED, None


class RallyStore:
    mission_type = m.MAV_MISSION_TYPE_RALLY
    max_items = ry.MAX_RALLY_POINTS

    def __init__(self, geofencing) -> None:
        self.g = geofencing

    def current(self) -> int:
        return -1

    def items(self) -> list[mi.MissionItem]:
        return list(self.g.rally_items)

    def validate(self, item: mi.MissionItem) -> None:
        ry.validate_rally_item(item)

    def commit(self, items: list[mi.MissionItem]) -> str:
        return self.g.set_rally_items(items)

    def clear(self) -> tuple[int, str | None]:
        self.g.set_rally_items([])
        return m.MAV_MISSION_ACCEPTED, None


def stores_for(vehicle) -> list:
    """The fence and rally stores of a vehicle that has a Geofencing (`vehicle.geofencing`)."""
    g = getattr(vehicle, "geofencing", None)
    return [] if g is None else [FenceStore(g), RallyStore(g)]
