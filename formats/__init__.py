"""File formats shared by the vehicle (autopilot/) and the ground tools (gcs_tools/), so that
neither imports the other: telemetry logs (:mod:`formats.tlog`), QGC WPL 110 mission files
(:mod:`formats.wpl`), QGroundControl ``.plan`` files with mission, geofence and rally points
(:mod:`formats.plan`), ``NAME VALUE`` parameter files (:mod:`formats.paramfile`) and the mission
item they and the vehicle's mission engine share (:mod:`formats.mission_item`).

Standard library only: the vehicle's core may import it (pymavlink is loaded lazily, by the
tlog reader alone).
"""
