"""File formats shared by the vehicle (autopilot/) and the ground tools (gcs_tools/), so that
neither imports the other: telemetry logs (:mod:`formats.tlog`), QGC WPL 110 mission files
(:mod:`formats.wpl`) and ``NAME VALUE`` parameter files (:mod:`formats.paramfile`).

Standard library only: the vehicle's core may import it (pymavlink is loaded lazily, by the
tlog reader alone).
"""
