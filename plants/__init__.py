"""Pure plant models, their environment and the sensor hardware that observes them.

Nothing here reads a clock, draws from a global RNG or does I/O: time, wind and RNGs are
passed in by the composition root (`autopilot.sitl`).
"""
