"""QGroundControl `.plan` files (JSON): the mission, the geofence and the rally points.

The layout is QGroundControl's (its dev guide, "Plan File Format"; `MissionController`,
`GeoFenceController`, `RallyPointController` of QGC 4.x): top level ``fileType "Plan"``,
``version 1``, ``mission`` (``items``, ``plannedHomePosition`` [lat, lon, alt AMSL],
``cruiseSpeed``, ``hoverSpeed``, ``firmwareType``, ``vehicleType``), ``geoFence`` (version 2:
``polygons`` [{inclusion, polygon [[lat, lon], ...]}], ``circles`` [{inclusion, circle
{center [lat, lon], radius}}], optional ``breachReturn``; version 1: one ``polygon``) and
``rallyPoints`` (``points`` [[lat, lon, alt], ...]).

Items are converted to what goes over the mission protocol, as QGroundControl does when it
uploads to ArduPilot:

- mission: item 0 is home (from plannedHomePosition), then every SimpleItem (``params`` is
  param1..4, lat, lon, alt; ``null`` is NaN); a ComplexItem (survey, corridor scan, structure
  scan) is flattened into the simple items QGroundControl saved with it. DO_JUMP's param1 is a
  ``doJumpId`` in the file and a sequence number on the vehicle;
- fence: each polygon vertex is a NAV_FENCE_POLYGON_VERTEX_INCLUSION/EXCLUSION item with
  param1 = the polygon's vertex count; each circle a NAV_FENCE_CIRCLE_INCLUSION/EXCLUSION with
  param1 = radius; breachReturn a NAV_FENCE_RETURN_POINT;
- rally: one NAV_RALLY_POINT per point, altitude relative to home.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from formats.errors import WaypointFileError
from formats.mission_item import MissionItem
from formats.wpl import read_text

MAV_CMD_DO_JUMP = 177
MAV_CMD_NAV_FENCE_RETURN_POINT = 5000
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION = 5003
MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION = 5004
MAV_CMD_NAV_RALLY_POINT = 5100
FRAME_GLOBAL = 0
FRAME_GLOBAL_RELATIVE_ALT = 3
FENCE_POLYGON = (MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION)
FENCE_CIRCLE = (MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION)
ALTITUDE_MODE = {FRAME_GLOBAL_RELATIVE_ALT: 1, FRAME_GLOBAL: 2, 6: 1, 5: 2, 10: 3, 11: 3}  # QGC AltitudeMode
FIRMWARE_ARDUPILOT = 3
VEHICLE_MULTIROTOR = 2


class PlanFileError(WaypointFileError):
    """A .plan file is not what QGroundControl writes; the message names the field."""


@dataclass
class Plan:
    """Mission (item 0 = home), fence and rally items, in mission-protocol terms."""

    mission: list[MissionItem] = field(default_factory=list)
    fence: list[MissionItem] = field(default_factory=list)
    rally: list[MissionItem] = field(default_factory=list)
    cruise_speed: float = 15.0
    hover_speed: float = 5.0
    firmware_type: int = FIRMWARE_ARDUPILOT
    vehicle_type: int = VEHICLE_MULTIROTOR


# -- reading ------------------------------------------------------------------------------------
def _num(v: Any, what: str, path: str, allow_null: bool = False) -> float:
    if v is None and allow_null:
        return math.nan
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise PlanFileError(f"{what} must be a number, got {v!r}", path=path)
    return float(v)


def _latlon(v: Any, what: str, path: str, n: int = 2) -> list[float]:
    if not isinstance(v, list) or len(v) < n:
        raise PlanFileError(f"{what} must be a list of {n} numbers, got {v!r}", path=path)
    out = [_num(x, what, path) for x in v[:n]]
    if not (-90 <= out[0] <= 90 and -180 <= out[1] <= 180):
        raise PlanFileError(f"{what} {out[:2]} is not a latitude/longitude", path=path)
    return out


def _simple_items(items: Any, path: str, where: str = "mission.items") -> list[dict]:
    """SimpleItems in order, with ComplexItems flattened."""
    if not isinstance(items, list):
        raise PlanFileError(f"{where} must be a list", path=path)
    out: list[dict] = []
    for k, it in enumerate(items):
        if not isinstance(it, dict):
            raise PlanFileError(f"{where}[{k}] must be an object", path=path)
        kind = it.get("type")
        if kind == "SimpleItem":
            out.append(it)
        elif kind == "ComplexItem":
            inner = (it.get("TransectStyleComplexItem") or {}).get("Items", it.get("Items"))
            if inner is None:
                raise PlanFileError(
                    f"{where}[{k}]: ComplexItem {it.get('complexItemType')!r} has no saved "
                    "Items to fly (re-save it in QGroundControl)",
                    path=path,
                )
            out.extend(_simple_items(inner, path, f"{where}[{k}].Items"))
        else:
            raise PlanFileError(f"{where}[{k}]: unknown item type {kind!r}", path=path)
    return out


def _mission(m: dict, path: str) -> tuple[list[MissionItem], dict]:
    home = _latlon(m.get("plannedHomePosition"), "mission.plannedHomePosition", path, 3)
    items = [MissionItem(0, 16, FRAME_GLOBAL, lat_deg=home[0], lon_deg=home[1], alt_m=home[2])]
    simple = _simple_items(m.get("items", []), path)
    jump_ids: dict[int, int] = {}
    for k, it in enumerate(simple):
        seq = k + 1
        params = it.get("params")
        if not isinstance(params, list) or len(params) != 7:
            raise PlanFileError(f"mission item {seq}: params must be a list of 7 values", path=path)
        p = [_num(v, f"mission item {seq} params", path, allow_null=True) for v in params]
        for name in ("command", "frame"):
            if not isinstance(it.get(name), int) or isinstance(it.get(name), bool):
                raise PlanFileError(f"mission item {seq}: {name} must be an integer", path=path)
        if "doJumpId" in it:
            jump_ids[int(it["doJumpId"])] = seq
        items.append(
            MissionItem(
                seq,
                it["command"],
                it["frame"],
                p[0],
                p[1],
                p[2],
                p[3],
                0.0 if math.isnan(p[4]) else p[4],
                0.0 if math.isnan(p[5]) else p[5],
                0.0 if math.isnan(p[6]) else p[6],
                autocontinue=1 if it.get("autoContinue", True) else 0,
            )
        )
    for k, item in enumerate(items):
        if item.command == MAV_CMD_DO_JUMP:
            target = int(item.param1)
            if target not in jump_ids:
                raise PlanFileError(f"mission item {k}: DO_JUMP to doJumpId {target}, which no item has", path=path)
            items[k] = replace(item, param1=float(jump_ids[target]))
    return items, m


def _fence(g: dict, path: str) -> list[MissionItem]:
    out: list[MissionItem] = []
    polygons = g.get("polygons")
    if polygons is None and "polygon" in g:  # version 1: one inclusion polygon
        polygons = [{"inclusion": True, "polygon": g["polygon"]}] if g["polygon"] else []
    for k, poly in enumerate(polygons or []):
        pts = poly.get("polygon") if isinstance(poly, dict) else None
        if not isinstance(pts, list) or len(pts) < 3:
            raise PlanFileError(f"geoFence.polygons[{k}] needs at least 3 vertices", path=path)
        cmd = FENCE_POLYGON[0] if poly.get("inclusion", True) else FENCE_POLYGON[1]
        for v in pts:
            lat, lon = _latlon(v, f"geoFence.polygons[{k}] vertex", path)
            out.append(MissionItem(len(out), cmd, FRAME_GLOBAL, float(len(pts)), lat_deg=lat, lon_deg=lon))
    for k, c in enumerate(g.get("circles") or []):
        circle = c.get("circle") if isinstance(c, dict) else None
        if not isinstance(circle, dict):
            raise PlanFileError(f"geoFence.circles[{k}] needs a circle object", path=path)
        lat, lon = _latlon(circle.get("center"), f"geoFence.circles[{k}].center", path)
        r = _num(circle.get("radius"), f"geoFence.circles[{k}].radius", path)
        if not r > 0:
            raise PlanFileError(f"geoFence.circles[{k}].radius {r:g} must be positive", path=path)
        cmd = FENCE_CIRCLE[0] if c.get("inclusion", True) else FENCE_CIRCLE[1]
        out.append(MissionItem(len(out), cmd, FRAME_GLOBAL, r, lat_deg=lat, lon_deg=lon))
    ret = g.get("breachReturn")
    if isinstance(ret, list) and len(ret) >= 2 and not (ret[0] == 0 and ret[1] == 0):
        lat, lon = _latlon(ret, "geoFence.breachReturn", path)
        alt = _num(ret[2], "geoFence.breachReturn altitude", path) if len(ret) > 2 else 0.0
        out.append(
            MissionItem(
                len(out), MAV_CMD_NAV_FENCE_RETURN_POINT, FRAME_GLOBAL_RELATIVE_ALT, lat_deg=lat, lon_deg=lon, alt_m=alt
            )
        )
    return out


def _rally(r: dict, path: str) -> list[MissionItem]:
    out = []
    for k, pt in enumerate(r.get("points") or []):
        lat, lon, alt = _latlon(pt, f"rallyPoints.points[{k}]", path, 3)
        out.append(
            MissionItem(k, MAV_CMD_NAV_RALLY_POINT, FRAME_GLOBAL_RELATIVE_ALT, lat_deg=lat, lon_deg=lon, alt_m=alt)
        )
    return out


def parse_plan(text: str, *, path: str = "<string>") -> Plan:
    """A Plan from .plan JSON text; PlanFileError names what is wrong."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanFileError(f"not JSON: {exc}", path=path, lineno=exc.lineno) from None
    if not isinstance(doc, dict) or doc.get("fileType") != "Plan":
        raise PlanFileError('fileType must be "Plan"', path=path)
    if doc.get("version") != 1:
        raise PlanFileError(f"version {doc.get('version')!r} not supported (1 is)", path=path)
    m = doc.get("mission")
    if not isinstance(m, dict):
        raise PlanFileError("mission must be an object", path=path)
    mission, meta = _mission(m, path)
    g = doc.get("geoFence") or {}
    r = doc.get("rallyPoints") or {}
    if not isinstance(g, dict) or not isinstance(r, dict):
        raise PlanFileError("geoFence and rallyPoints must be objects", path=path)
    return Plan(
        mission,
        _fence(g, path),
        _rally(r, path),
        cruise_speed=float(meta.get("cruiseSpeed", 15.0)),
        hover_speed=float(meta.get("hoverSpeed", 5.0)),
        firmware_type=int(meta.get("firmwareType", FIRMWARE_ARDUPILOT)),
        vehicle_type=int(meta.get("vehicleType", VEHICLE_MULTIROTOR)),
    )


def load_plan(path: str | Path) -> Plan:
    return parse_plan(read_text(path, PlanFileError), path=str(path))


# -- writing ------------------------------------------------------------------------------------
def _json_num(v: float) -> float | int | None:
    if isinstance(v, float) and math.isnan(v):
        return None
    return int(v) if float(v).is_integer() and abs(v) < 1e15 else v


def _simple(item: MissionItem) -> dict:
    d: dict[str, Any] = {
        "autoContinue": bool(item.autocontinue),
        "command": item.command,
        "doJumpId": item.seq,
        "frame": item.frame,
        "params": [
            _json_num(v)
            for v in (item.param1, item.param2, item.param3, item.param4, item.lat_deg, item.lon_deg, item.alt_m)
        ],
        "type": "SimpleItem",
    }
    if item.frame in ALTITUDE_MODE and item.has_position:
        d.update(
            {"AMSLAltAboveTerrain": None, "Altitude": _json_num(item.alt_m), "AltitudeMode": ALTITUDE_MODE[item.frame]}
        )
    return d


def _fence_json(items: list[MissionItem]) -> dict:
    polygons, circles, ret = [], [], None
    i = 0
    while i < len(items):
        it = items[i]
        if it.command in FENCE_POLYGON:
            n = int(it.param1)
            group = items[i : i + n]
            if n < 3 or len(group) < n or any(g.command != it.command for g in group):
                raise ValueError(f"fence item {i}: polygon of {n} vertices is incomplete")
            polygons.append(
                {
                    "inclusion": it.command == FENCE_POLYGON[0],
                    "polygon": [[g.lat_deg, g.lon_deg] for g in group],
                    "version": 1,
                }
            )
            i += n
            continue
        if it.command in FENCE_CIRCLE:
            circles.append(
                {
                    "circle": {"center": [it.lat_deg, it.lon_deg], "radius": _json_num(it.param1)},
                    "inclusion": it.command == FENCE_CIRCLE[0],
                    "version": 1,
                }
            )
        elif it.command == MAV_CMD_NAV_FENCE_RETURN_POINT:
            ret = [it.lat_deg, it.lon_deg, it.alt_m]
        else:
            raise ValueError(f"fence item {i}: command {it.command} is not a fence item")
        i += 1
    out: dict[str, Any] = {"circles": circles, "polygons": polygons, "version": 2}
    if ret is not None:
        out["breachReturn"] = ret
    return out


def format_plan(plan: Plan) -> str:
    """The plan as QGroundControl-style JSON text (newline-terminated)."""
    if not plan.mission:
        raise ValueError("a plan needs at least the home item")
    home = plan.mission[0]
    doc = {
        "fileType": "Plan",
        "geoFence": _fence_json(plan.fence),
        "groundStation": "mavsitl gcs_tools",
        "mission": {
            "cruiseSpeed": _json_num(plan.cruise_speed),
            "firmwareType": plan.firmware_type,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": _json_num(plan.hover_speed),
            "items": [_simple(it) for it in plan.mission[1:]],
            "plannedHomePosition": [home.lat_deg, home.lon_deg, home.alt_m],
            "vehicleType": plan.vehicle_type,
            "version": 2,
        },
        "rallyPoints": {"points": [[it.lat_deg, it.lon_deg, it.alt_m] for it in plan.rally], "version": 2},
        "version": 1,
    }
    return json.dumps(doc, indent=4, sort_keys=False) + "\n"


def save_plan(path: str | Path, plan: Plan) -> None:
    Path(path).write_text(format_plan(plan), encoding="utf-8")


def is_plan_file(path: str | Path) -> bool:
    """True for a .plan name, or a file whose text starts with a JSON object."""
    p = Path(path)
    if p.suffix.lower() == ".plan":
        return True
    try:
        with p.open(encoding="utf-8") as f:
            return f.read(64).lstrip("\ufeff \t\r\n").startswith("{")
    except (OSError, UnicodeDecodeError):
        return False
