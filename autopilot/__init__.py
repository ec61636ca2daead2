"""The flight stack: what every vehicle shares (stack and mode base, mission engine, hal,
frames, params, estimation, control, mixer), the vehicles (`vehicles/<v>/`), the MAVLink
services and the composition root (`sitl/`).

The core never imports `plants`, `pymavlink` or `can`; only `autopilot.sitl` (the composition
root), `autopilot.mavlink` and the sinks touch I/O libraries.
"""

__version__ = "0.1.0"
