"""Dependency rules of DESIGN.md, held by a test: plants know only the boundary modules of the
autopilot; the autopilot core imports neither plants, pymavlink nor python-can; the vehicle
and the ground tools share formats/ and import nothing of each other but named public types;
no modules import each other; parameter names fit MAVLink's 16 characters and are unique."""

from __future__ import annotations

import ast
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BOUNDARY = {"autopilot.hal", "autopilot.airframe", "autopilot.frames"}
EDGE_PACKAGES = (
    "autopilot/sitl/",
    "autopilot/mavlink/",
    "autopilot/analysis/",
    "autopilot/can_mirror/",
    "autopilot/campaign/",
)
# autopilot/vehicles/<v>/study.py (and its <v>/*_study.py helpers) runs the seed study on the plant: an edge module
STUDY_MODULE = "study.py"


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


# -- vehicle and ground tools: neither leans on the other --------------------------------------

# What gcs_tools may import from autopilot: the DroneCAN mirror's wire codec and bus opener.
# They are the vehicle's CAN contract (as MAVLink is pymavlink's), import no other autopilot
# module (held below), and moving them out of autopilot/ would split the mirror from its codec.
PUBLIC_AUTOPILOT = {"autopilot.can_mirror", "autopilot.can_mirror.encoding", "autopilot.can_mirror.buses"}
# The one place autopilot may use a ground tool: the pytest plugin is test tooling that flies a
# vehicle and judges its tlog with the ground tools' comparison, as a test does.
AUTOPILOT_TO_GCS_ALLOWED = {("autopilot/sitl/pytest_plugin.py", "gcs_tools.tlogcompare")}


def test_autopilot_imports_no_ground_tools():
    for rel, full in py_files("autopilot"):
        for mod in imports_of(full):
            if mod.split(".")[0] == "gcs_tools":
                assert (rel, mod) in AUTOPILOT_TO_GCS_ALLOWED, f"{rel} imports {mod}"


def test_ground_tools_import_only_formats_and_public_autopilot_types():
    for rel, full in py_files("gcs_tools"):
        for mod in imports_of(full):
            if mod.split(".")[0] == "autopilot":
                assert mod in PUBLIC_AUTOPILOT, f"{rel} imports {mod} (allowed: {sorted(PUBLIC_AUTOPILOT)})"


def test_public_autopilot_types_import_no_other_autopilot_module():
    for rel, full in py_files("autopilot/can_mirror"):
        for mod in imports_of(full):
            if mod.split(".")[0] == "autopilot":
                assert mod.startswith("autopilot.can_mirror"), f"{rel} imports {mod}"


def test_formats_import_neither_the_vehicle_nor_the_ground_tools():
    for rel, full in py_files("formats"):
        for mod in imports_of(full):
            assert mod.split(".")[0] not in ("autopilot", "gcs_tools", "plants", "numpy", "can"), f"{rel} imports {mod}"
            if mod.split(".")[0] == "pymavlink":
                assert rel == "formats/tlog.py", f"{rel} imports {mod} (only the tlog reader may, lazily)"


# -- no import cycles --------------------------------------------------------------------------

PACKAGES = ("autopilot", "plants", "gcs_tools", "formats")


def module_files() -> dict[str, str]:
    """{dotted module name: file} for every module of the project's packages."""
    out = {}
    for pkg in PACKAGES:
        for rel, full in py_files(pkg):
            name = rel[:-3].replace("/", ".")
            out[name[: -len(".__init__")] if name.endswith(".__init__") else name] = full
    return out


def module_imports(name: str, full: str, modules: dict[str, str]) -> set[str]:
    """The project modules `name` imports (anywhere in the file); ``from P import N`` counts as
    importing P.N when that is a module. A package's own submodules importing it are not edges
    back (Python runs a package's __init__ before its submodules anyway)."""
    is_pkg = full.endswith("__init__.py")
    tree = ast.parse(open(full, encoding="utf-8").read())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = name.split(".") if is_pkg else name.split(".")[:-1]
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in modules:
                t = t.rpartition(".")[0]
            if t and t != name and not name.startswith(t + "."):
                out.add(t)
    return out


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index, low, on_stack, stack, cycles, counter = {}, {}, set(), [], [], [0]
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter[0]
                    counter[0] += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    m = stack.pop()
                    on_stack.discard(m)
                    comp.append(m)
                    if m == node:
                        break
                if len(comp) > 1:
                    cycles.append(sorted(comp))
    return cycles


def test_the_cycle_finder_finds_a_cycle_and_no_false_one():
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert import_cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def test_no_modules_import_each_other():
    modules = module_files()
    graph = {name: module_imports(name, full, modules) for name, full in modules.items()}
    cycles = import_cycles(graph)
    assert not cycles, "import cycles (each list imports itself round the loop): " + "; ".join(
        " <-> ".join(c) for c in cycles
    )
