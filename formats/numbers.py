"""Number formatting helpers shared by the file writers (WPL, parameter files)."""

import math
import struct

_F32 = struct.Struct("<f")


def to_float32(value: float) -> float:
    """Round ``value`` to the nearest IEEE single (what MAVLink float fields carry)."""
    return _F32.unpack(_F32.pack(value))[0]


def shortest_float32(value: float) -> float:
    """The float with the fewest digits that still encodes to the same float32.

    A float32 such as 12.3 arrives as 12.300000190734863; this returns 12.3.
    Non-finite values are returned unchanged.
    """
    value = float(value)
    if not math.isfinite(value):
        return value
    packed = _F32.pack(value)
    for digits in range(1, 10):
        candidate = float(f"{value:.{digits}g}")
        if _F32.pack(candidate) == packed:
            return candidate
    return value


def format_fixed(value: float, decimals: int) -> str:
    """Fixed-point text for ``value``, falling back to repr when that would lose bits."""
    text = f"{value:.{decimals}f}"
    if float(text) == value:
        return text
    return repr(float(value))


def format_param_value(value: float) -> str:
    """Parameter value text: integral values without a fraction, others shortest float32."""
    if math.isfinite(value) and float(value).is_integer() and abs(value) < 2**53:
        return str(int(value))
    return repr(shortest_float32(value))
