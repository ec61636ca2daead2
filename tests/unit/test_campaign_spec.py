"""Campaign specs: the product of the axes, and refusals with the line and the reason before
anything runs; the summary statistics and the comparison of two campaigns."""

from __future__ import annotations

import math
import os

import pytest

from autopilot.campaign import report
from autopilot.campaign.spec import SpecError, case_hash, parse_spec

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

ISSUE_FORM = """\
[campaign]
name = "quad-steps"
[axes]
plant = ["quadcopter"]
controller = ["pid", "lqr"]
scenario = ["step-xyz"]
seed = "1..4"
SIM_WIND_SPD = [0, 3]
"""


def test_the_issue_form_expands_to_the_product_of_its_axes():
    spec = parse_spec(ISSUE_FORM)
    cases = spec.cases()
    assert len(cases) == 2 * 4 * 2
    assert {c.controller for c in cases} == {"pid", "lqr"}
    assert sorted({c.seed for c in cases}) == [1, 2, 3, 4]
    assert {dict(c.params)["SIM_WIND_SPD"] for c in cases} == {0.0, 3.0}
    assert len({c.key for c in cases}) == 16  # every case its own key
    assert spec.cell_axes == ["plant", "controller", "scenario", "SIM_WIND_SPD"]


def test_case_hash_ignores_the_spelling_of_a_number():
    a = {"plant": "dora", "controller": "obs1", "scenario": "wind-hover", "seed": 1, "params": {"X": 3}}
    b = {**a, "params": {"X": 3.0}}
    assert case_hash(a) == case_hash(b)
    assert case_hash(a) != case_hash({**a, "seed": 2})


def _refused(text: str) -> SpecError:
    with pytest.raises(SpecError) as e:
        parse_spec(text, "bad.toml")
    return e.value


@pytest.mark.parametrize(
    "old, new, line, words",
    [
        ('plant = ["quadcopter"]', 'plant = ["hovercraft"]', 4, "unknown plant 'hovercraft'"),
        ('controller = ["pid", "lqr"]', 'controller = ["pid", "mpc"]', 5, "no controller 'mpc'"),
        ('scenario = ["step-xyz"]', 'scenario = ["barrel-roll"]', 6, "no scenario 'barrel-roll'"),
        ('seed = "1..4"', 'seed = "4..1"', 7, "empty range"),
        ("SIM_WIND_SPD = [0, 3]", "SIM_WIND_SPD = [0, 300]", 8, "300 outside its range [0, 40]"),
        ("SIM_WIND_SPD = [0, 3]", "SIM_WIND_SPX = [0, 3]", 8, "no such parameter"),
        ("SIM_WIND_SPD = [0, 3]", "wind = [0, 3]", 8, "unknown axis 'wind'"),
        ("SIM_WIND_SPD = [0, 3]", "SIM_WIND_SPD = []", 8, "product is empty"),
        ("SIM_WIND_SPD = [0, 3]", "CTRL_TYPE = [0, 1]", 8, "set by the controller axis"),
        ('scenario = ["step-xyz"]', 'scenario = ["missions/nowhere.waypoints"]', 6, "not found"),
    ],
)
def test_a_bad_spec_is_refused_with_its_line_and_reason(old, new, line, words):
    err = _refused(ISSUE_FORM.replace(old, new))
    assert err.line == line, str(err)
    assert words in err.reason
    assert str(err).startswith(f"bad.toml:{line}: ")


def test_broken_toml_gives_the_parser_line():
    err = _refused(ISSUE_FORM.replace('seed = "1..4"', "seed = [1, 2"))
    assert err.line in (7, 8) and "TOML" in err.reason


def test_a_missing_scenario_axis_is_refused():
    err = _refused(ISSUE_FORM.replace('scenario = ["step-xyz"]\n', ""))
    assert "needs scenario" in err.reason and err.line == 3


def test_every_shipped_campaign_is_valid():
    folder = os.path.join(ROOT, "missions", "campaigns")
    specs = [os.path.join(d, f) for d, _, fs in os.walk(folder) for f in fs if f.endswith(".toml")]
    assert len(specs) >= 6
    from autopilot.campaign.spec import load_spec

    for path in specs:
        assert load_spec(path).cases(), path


def _row(ctrl, seed, value, status="ok"):
    return {
        "campaign": "c",
        "spec_hash": "s",
        "case_hash": f"{ctrl}{seed}",
        "git_rev": "r",
        "plant": "dora",
        "controller": ctrl,
        "scenario": "wind-hover",
        "seed": seed,
        "SIM_MAG_RND": 0.1,
        "status": status,
        "error": "" if status == "ok" else "boom",
        "attempts": 1,
        "worker": "w",
        "wall_s": 1.0,
        **({"diameter_m": value} if status == "ok" else {}),
    }


def test_summary_statistics_per_cell():
    rows = [_row("obs1", s, v) for s, v in zip(range(1, 21), range(1, 21))] + [_row("obs1", 99, 0, "failed")]
    axes, summary = report.summarise(rows)
    assert axes == ["plant", "controller", "scenario", "SIM_MAG_RND"]
    (s,) = summary
    assert (s["count"], s["failures"]) == (20, 1)
    assert s["mean"] == pytest.approx(10.5) and s["median"] == pytest.approx(10.5)
    assert s["std"] == pytest.approx(5.91608, rel=1e-5)
    assert s["p5"] == pytest.approx(1.95) and s["p95"] == pytest.approx(19.05)
    text = report.table(axes, summary)
    assert "failures 1" in text and "diameter_m" in text


def test_compare_flags_a_cell_that_moved_beyond_its_spread_and_not_one_within():
    base = [_row("obs1", s, 10 + (s % 3)) for s in range(12)] + [_row("obs3", s, 5 + (s % 3)) for s in range(12)]
    moved = [_row("obs1", s, 10 + (s % 3) + 0.1) for s in range(12)] + [_row("obs3", s, 8 + (s % 3)) for s in range(12)]
    axes, cmp = report.compare(base, moved)
    by = {r["controller"]: r for r in cmp}
    assert not by["obs1"]["moved"]  # 0.1 against a spread of about 0.85
    assert by["obs3"]["moved"] and by["obs3"]["delta"] == pytest.approx(3.0)
    assert "1 of 2 cell metrics moved" in report.compare_text(axes, cmp)


def test_deterministic_cells_move_on_any_change():
    a = [_row("obs1", 1, 10.0)]
    axes, same = report.compare(a, [_row("obs1", 1, 10.0)])
    assert not same[0]["moved"]
    axes, diff = report.compare(a, [_row("obs1", 1, 10.001)])
    assert diff[0]["moved"] and math.isclose(diff[0]["delta"], 0.001, rel_tol=1e-6)


def test_the_progress_line_is_drawn_on_a_terminal_and_quiet_otherwise():
    import io

    from autopilot.campaign.driver import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        p = Progress(10, 2, stream=stream)
        p.update(True)
        p.update(False)
        p.close()
    assert "4/10 runs, 1 failed" in tty.getvalue() and "runs/s" in tty.getvalue() and "s left" in tty.getvalue()
    assert pipe.getvalue() == ""
