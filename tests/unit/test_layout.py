"""The layout of issue 12, held by a test: no module under autopilot/ is longer than 500 lines,
no two modules import each other (directly or round a longer loop, TYPE_CHECKING imports
included), and every vehicle package has the same core files."""

from __future__ import annotations

import ast
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MAX_LINES = 500
VEHICLES = ("copter", "airship", "dora", "b747")
CORE_FILES = ("stack.py", "modes.py", "mission.py", "params.py", "study.py")


def _modules(top: str) -> dict[str, str]:
    out = {}
    for dirpath, _dirs, files in os.walk(os.path.join(ROOT, top)):
        for f in files:
            if f.endswith(".py"):
                full = os.path.join(dirpath, f)
                rel = os.path.relpath(full, ROOT)[:-3].replace(os.sep, ".")
                out[rel.removesuffix(".__init__")] = full
    return out


def _imports(path: str, known: set[str]) -> set[str]:
    tree = ast.parse(open(path, encoding="utf-8").read())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        found |= {n for n in names if n in known}
    return found


def test_no_module_under_autopilot_is_longer_than_500_lines():
    long = {}
    for name, path in _modules("autopilot").items():
        n = sum(1 for _ in open(path, encoding="utf-8"))
        if n > MAX_LINES:
            long[name] = n
    assert not long, long


def test_no_two_modules_import_each_other():
    mods = {**_modules("autopilot"), **_modules("plants")}
    known = set(mods)
    graph = {m: _imports(p, known) - {m} for m, p in mods.items()}
    # a package importing its own submodule (re-export) is not a loop
    graph = {m: {d for d in deps if not d.startswith(m + ".")} for m, deps in graph.items()}
    loops = []
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                loops.append(path[path.index(d) :] + [d] if d in path else [m, d])
            elif d not in state:
                visit(d, path + [d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not loops, loops


def test_every_vehicle_package_has_the_same_core_files():
    for v in VEHICLES:
        folder = os.path.join(ROOT, "autopilot", "vehicles", v)
        missing = [f for f in CORE_FILES if not os.path.exists(os.path.join(folder, f))]
        assert not missing, (v, missing)
        assert os.path.exists(os.path.join(ROOT, "plants", v, "model.py")), v
        assert os.path.exists(os.path.join(ROOT, "plants", v, "seed.py")), v
        assert os.path.exists(os.path.join(ROOT, "autopilot", "sitl", f"{v}.py")), v
