"""The exceptions of the shared file formats."""

from __future__ import annotations


class FormatError(Exception):
    """Base class: a file (or a packet) is not in the format it should be."""


class WaypointFileError(FormatError, ValueError):
    """A QGC WPL file is malformed; ``lineno`` is 1-based (0 if not line specific)."""

    def __init__(self, message: str, *, path: str = "<string>", lineno: int = 0):
        self.path = path
        self.lineno = lineno
        self.reason = message
        where = f"{path}:{lineno}" if lineno else path
        super().__init__(f"{where}: {message}")


class ParamFileError(FormatError, ValueError):
    """A ``NAME VALUE`` parameter file is malformed."""
