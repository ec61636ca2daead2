"""`python -m autopilot compare`: both laws on one scenario, a metrics table and a PNG."""

from __future__ import annotations

import os

from autopilot.sitl.cli import main


def test_compare_altitude_ramp_prints_both_laws_and_writes_the_plot(tmp_path, capsys):
    prefix = str(tmp_path / "cmp")
    assert main(["compare", "--scenario", "altitude-ramp", "--png", prefix]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.startswith(("PID", "LQR"))]
    assert [r[0] for r in rows] == ["PID", "LQR"]
    for r in rows:
        rise, settle, over, ss = (float(v) for v in r[2:6])
        assert 7.0 < rise < 9.0  # a 10 m climb at 1 m/s: 10-90 % takes 8 s
        assert over < 5.0 and ss < 0.05
    png = prefix + "-altitude-ramp.png"
    assert os.path.getsize(png) > 10_000
    with open(png, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_compare_rejects_an_unknown_scenario(capsys):
    assert main(["compare", "--scenario", "loop-the-loop"]) == 2
    assert "unknown scenario 'loop-the-loop'" in capsys.readouterr().err
