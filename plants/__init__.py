"""Pure plant models, their environment and the sensor hardware that observes them: one package
per vehicle (model, seed data, its own sensors) and `common/` for what they share.

Nothing here reads a clock, draws from a global RNG or does I/O: time, wind and RNGs are
passed in by the composition root (`autopilot.sitl`).
"""
