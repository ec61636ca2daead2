"""Exceptions raised by gcs_tools; each carries the CLI exit code it maps to. The file-format
errors (WaypointFileError, ParamFileError, the tlog errors) are formats.errors' and map to
EXIT_FAILURE (see cli.main)."""

from formats.errors import FormatError, ParamFileError, WaypointFileError  # noqa: F401 (re-exported)

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_LINK = 3
EXIT_TIMEOUT = 4
EXIT_REFUSED = 5
EXIT_INTERRUPTED = 130


class GcsError(Exception):
    """Base class for every gcs_tools failure."""

    exit_code = EXIT_FAILURE


class NoVehicleError(GcsError):
    """No vehicle HEARTBEAT arrived while connecting."""

    exit_code = EXIT_LINK


class LinkLostError(GcsError):
    """The vehicle stopped sending HEARTBEATs."""

    exit_code = EXIT_LINK


class OverallTimeoutError(GcsError, TimeoutError):
    """The command's overall --timeout expired."""

    exit_code = EXIT_TIMEOUT


class CommandRefusedError(GcsError):
    """The vehicle answered a COMMAND_LONG with a final non-ACCEPTED COMMAND_ACK."""

    exit_code = EXIT_REFUSED

    def __init__(self, command: int, result: int, message: str):
        self.command = command
        self.result = result
        super().__init__(message)


class CommandNoAckError(GcsError):
    """The vehicle never acknowledged a COMMAND_LONG."""


class MissionError(GcsError):
    """A mission transfer failed (no answer or protocol violation)."""


class TransferTimeoutError(GcsError, TimeoutError):
    """A mission or parameter transfer ran out of its overall time (exit 4, like --timeout);
    the message says how far it got."""

    exit_code = EXIT_TIMEOUT


class MissionTimeoutError(TransferTimeoutError, MissionError):
    """A mission transfer did not finish in time."""


class MissionRejectedError(MissionError):
    """The vehicle ended a mission transfer with a non-ACCEPTED MISSION_ACK."""

    def __init__(self, result: int, result_name: str, message: str):
        self.result = result
        self.result_name = result_name
        super().__init__(message)


class ParamError(GcsError):
    """A parameter transfer failed."""


class ParamTimeoutError(TransferTimeoutError, ParamError):
    """A parameter download did not finish in time."""


class ParamNotFoundError(ParamError):
    """The vehicle did not answer a read of the named parameter."""


class ParamRefusedError(ParamError):
    """The vehicle echoed a different value than the one requested."""

    def __init__(self, name: str, requested: float, actual: float):
        self.name = name
        self.requested = requested
        self.actual = actual
        super().__init__(f"vehicle refused {name}={requested:g}: it kept {name}={actual:g}")


class FlightError(GcsError):
    """The flight did not go as commanded (e.g. disarmed in the air)."""
