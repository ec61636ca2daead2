"""Number formatting helpers: the shared :mod:`formats.numbers`, under its old name."""

from formats.numbers import (  # noqa: F401 (re-exported)
    format_fixed,
    format_param_value,
    shortest_float32,
    to_float32,
)
