"""The flight stack: parameters, estimation, control, modes, missions, MAVLink services.

The core never imports `plants`, `pymavlink` or `can`; only `autopilot.sitl` (the composition
root), `autopilot.mavlink` and the sinks touch I/O libraries.
"""
__version__ = "0.1.0"
