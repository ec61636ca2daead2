"""The order ./run-tests' second pass starts the paced e2e tests in (tests/conftest.py)."""

from __future__ import annotations

import os
from pathlib import Path
from types import SimpleNamespace

import conftest

TESTS = Path(os.path.dirname(conftest.__file__))


def item(module: str, name: str, param: str = "") -> SimpleNamespace:
    return SimpleNamespace(path=TESTS / module, originalname=name, nodeid=f"{module}::{name}{param}")


def ids(items) -> list[str]:
    return [i.nodeid for i in items]


def test_listed_tests_go_longest_first_and_the_rest_keep_their_order(monkeypatch):
    monkeypatch.setattr(conftest, "LONG_TESTS_S", {"e2e/a.py::long": 30, "e2e/b.py::mid": 20})
    monkeypatch.setattr(conftest, "WHOLE_MODULES", set())
    items = [item("e2e/c.py", "short1"), item("e2e/b.py", "mid"), item("e2e/c.py", "short2"), item("e2e/a.py", "long")]
    got = conftest.longest_first(items, workers=2, worksteal=False)
    assert ids(got) == ["e2e/a.py::long", "e2e/b.py::mid", "e2e/c.py::short1", "e2e/c.py::short2"]


def test_work_stealing_deals_the_sorted_tests_round_robin_and_a_module_block_stays_whole(monkeypatch):
    monkeypatch.setattr(conftest, "LONG_TESTS_S", {"e2e/a.py::t": 40, "e2e/m.py": 50, "e2e/b.py::t": 30})
    monkeypatch.setattr(conftest, "WHOLE_MODULES", {"e2e/m.py"})
    items = [
        item("e2e/s.py", "s1"),
        item("e2e/m.py", "m1"),
        item("e2e/a.py", "t", "[1]"),
        item("e2e/a.py", "t", "[2]"),
        item("e2e/m.py", "m2"),
        item("e2e/b.py", "t"),
        item("e2e/s.py", "s2"),
    ]
    got = ids(conftest.longest_first(items, workers=2, worksteal=True))
    # sorted units: m-block 50, a[1] 40, a[2] 40, b 30, s1, s2; dealt alternately to two shares
    assert got == [
        "e2e/m.py::m1",
        "e2e/m.py::m2",
        "e2e/a.py::t[2]",
        "e2e/s.py::s1",
        "e2e/a.py::t[1]",
        "e2e/b.py::t",
        "e2e/s.py::s2",
    ]
    assert sorted(got) == sorted(ids(items))  # nothing lost or repeated
