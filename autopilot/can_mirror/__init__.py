"""DroneCAN mirror of the actuator outputs: a sink on an injected python-can bus.

Only this package (with the composition root) imports python-can and dronecan; the flight
stack's core does not. ``CanMirror`` publishes, ``open_bus`` opens a bus from a spec string,
``encoding`` holds the DSDL encoding and the decoding helpers.
"""

from autopilot.can_mirror.buses import (
    BusUnavailableError,
    CanBusError,
    PtySlcanBus,
    UnknownBusSpecError,
    open_bus,
)
from autopilot.can_mirror.mirror import CanMirror

__all__ = ["CanMirror", "open_bus", "CanBusError", "UnknownBusSpecError", "BusUnavailableError", "PtySlcanBus"]
