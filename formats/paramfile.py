"""``NAME VALUE`` text files: ArduPilot/MAVProxy parameter files, and files of the same
shape such as tlogcompare's ``FIELD TOLERANCE`` lists.

One pair a line, separated by white space (or by one of ``separators``, ``,`` for parameter
files as MAVProxy writes them); ``#`` starts a comment; blank lines are skipped. What a name
or a value must be is the caller's business: :func:`iter_pairs` only splits the lines.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping

from formats.errors import ParamFileError
from formats.numbers import format_param_value


def iter_pairs(
    lines: Iterable[str],
    *,
    path: str = "<string>",
    separators: str = ",",
    expected: str = "NAME VALUE",
    error: type[Exception] = ParamFileError,
) -> Iterator[tuple[int, str, str]]:
    """Yield ``(lineno, name, value_text)`` for each pair (lineno 1-based); a line that is
    not one pair raises ``error("PATH:LINENO: expected 'NAME VALUE', got 'LINE'")``."""
    for lineno, raw in enumerate(lines, 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        for sep in separators:
            line = line.replace(sep, " ")
        parts = line.split()
        if len(parts) != 2:
            raise error(f"{path}:{lineno}: expected '{expected}', got {raw.strip()!r}")
        yield lineno, parts[0], parts[1]


def format_params(params: Mapping[str, float]) -> str:
    """``NAME VALUE`` lines sorted by name, values as :func:`formats.numbers.format_param_value`."""
    return "".join(f"{name} {format_param_value(params[name])}\n" for name in sorted(params))
