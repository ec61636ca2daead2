"""Dependency rules of DESIGN.md, held by a test: plants know only the boundary modules of the
autopilot; the autopilot core imports neither plants, pymavlink nor python-can; parameter
names fit MAVLink's 16 characters and are unique."""
from __future__ import annotations

import ast
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BOUNDARY = {"autopilot.hal", "autopilot.airframe", "autopilot.frames"}
EDGE_PACKAGES = ("autopilot/sitl/", "autopilot/mavlink/", "autopilot/analysis/", "autopilot/can_mirror/")
STUDY_MODULE = "/study.py"  # autopilot/vehicles/<v>/study.py runs the seed study on the plant: an edge module


def imports_of(path: str) -> set[str]:
    tree = ast.parse(open(path, encoding="utf-8").read())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


def py_files(folder: str):
    for dirpath, _dirs, files in os.walk(os.path.join(ROOT, folder)):
        for f in files:
            if f.endswith(".py"):
                full = os.path.join(dirpath, f)
                yield os.path.relpath(full, ROOT).replace(os.sep, "/"), full


def test_plants_import_only_the_autopilot_boundary_modules():
    for rel, full in py_files("plants"):
        for mod in imports_of(full):
            if mod.startswith("autopilot"):
                assert mod in BOUNDARY, f"{rel} imports {mod}"
            assert not mod.startswith(("pymavlink", "can", "socket")), f"{rel} imports {mod}"


def test_autopilot_core_imports_no_plants_pymavlink_or_can():
    for rel, full in py_files("autopilot"):
        if rel.startswith(EDGE_PACKAGES) or (rel.startswith("autopilot/vehicles/") and rel.endswith(STUDY_MODULE)):
            continue
        for mod in imports_of(full):
            assert not mod.startswith(("plants", "pymavlink", "can", "dronecan", "socket")), f"{rel} imports {mod}"


def test_the_can_mirror_imports_no_plants_pymavlink_or_sockets():
    for rel, full in py_files("autopilot/can_mirror"):
        for mod in imports_of(full):
            assert not mod.startswith(("plants", "pymavlink", "socket")), f"{rel} imports {mod}"


def test_parameter_names_are_unique_and_fit_mavlink():
    from autopilot.sitl.vehicles import PLANTS, vehicle_class
    for plant in PLANTS:
        names = vehicle_class(plant)().params.names()
        assert len(names) == len(set(names)), plant
        assert all(0 < len(n) <= 16 for n in names), plant
