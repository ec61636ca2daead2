"""QGC WPL 110 mission files: the shared :mod:`formats.wpl`, under the name the ground tools
have always used."""

from formats.wpl import (  # noqa: F401 (re-exported)
    FIELD_NAMES,
    HEADER,
    MissionItem,
    WaypointFileError,
    check_sequence,
    format_wpl,
    load_wpl,
    parse_line,
    parse_wpl,
    save_wpl,
    takeoff_altitude,
)
