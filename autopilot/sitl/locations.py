"""Named homes for `--home NAME`, read from locations files in ArduPilot's format
(`NAME=LAT,LON,ALT_M,HEADING_DEG`, '#' comments): the one shipped here, then
~/.config/ardupilot/locations.txt, then $MAVSITL_LOCATIONS (later files override)."""

from __future__ import annotations

import math
import os

BUILTIN = os.path.join(os.path.dirname(__file__), "locations.txt")


def files() -> list[str]:
    out = [BUILTIN, os.path.join(os.path.expanduser("~"), ".config", "ardupilot", "locations.txt")]
    if os.environ.get("MAVSITL_LOCATIONS"):
        out.append(os.environ["MAVSITL_LOCATIONS"])
    return out


def parse(text: str) -> dict[str, tuple[float, float, float, float]]:
    """Entries of one file; lines that are not a valid NAME=LAT,LON,ALT,HDG are skipped, as
    sim_vehicle.py skips them."""
    out = {}
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        name, eq, value = line.partition("=")
        if not eq or not name.strip():
            continue
        try:
            vals = [float(v) for v in value.split(",")]
        except ValueError:
            continue
        if len(vals) == 3:
            vals.append(0.0)
        if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
            continue
        lat, lon, alt, hdg = vals
        if -90 <= lat <= 90 and -180 <= lon <= 180:
            out[name.strip().upper()] = (lat, lon, alt, hdg % 360.0)
    return out


def table() -> dict[str, tuple[float, float, float, float]]:
    out: dict[str, tuple[float, float, float, float]] = {}
    for path in files():
        try:
            with open(path, encoding="utf-8", errors="replace") as fh:
                out.update(parse(fh.read()))
        except OSError:
            continue
    return out


def lookup(name: str) -> tuple[float, float, float, float] | None:
    if not name or "," in name:
        return None
    return table().get(name.strip().upper())


def names_hint() -> str:
    names = sorted(table())
    return ", ".join(names[:8]) + (", ..." if len(names) > 8 else "")
