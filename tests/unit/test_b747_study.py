"""The seed-study module's interface (`python -m autopilot compare --plant b747`)."""
from __future__ import annotations

import os

from autopilot.analysis import b747_study as study


def test_unknown_scenario_returns_2_with_a_message(capsys):
    assert study.run("no-such", 0, "x") == 2
    assert "unknown b747 scenario 'no-such'" in capsys.readouterr().err


def test_table2_prints_seed_and_ours_side_by_side_and_writes_the_png(tmp_path, capsys):
    prefix = str(tmp_path / "cmp")
    assert study.DEFAULT_SCENARIO in study.SCENARIOS
    assert study.run("table2", 0, prefix) == 0
    out = capsys.readouterr().out
    assert "0.460 / 0.4602" in out and "115 / 113.5" in out       # v PP overshoot, phi PP settling
    assert "dr = -2.731 rad" in out
    assert os.path.getsize(prefix + "-table2.png") > 10000


def test_surface_limits_show_the_seed_gain_pinned_at_the_rudder_stop(tmp_path, capsys):
    assert study.run("surface-limits", 0, str(tmp_path / "c")) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("PP seed Eq.44    rudder at its stop"))
    assert float(line.split("for")[1].split("s")[0]) > 1.0
