"""The quadcopter flies seed 002's SFB-Fuzzy law (CTRL_TYPE 2) on the full stack in simulated
time: it holds a hover and flies `compare`'s 0.4 m x/y/z step. The seed's Table 4.7 figures
(z rise 0.0356 s) need about 58 g of thrust (digest C-12) and an unprinted K, so the bounds
here are what the realistic vehicle does with our LQR-designed K (docs/lqr.md)."""

from __future__ import annotations

import math

import pytest

from autopilot.analysis import compare as cp


@pytest.fixture(scope="module")
def hovering():
    return cp._hovering(2, 3)


def test_sfb_fuzzy_holds_a_hover(hovering):
    v, c = hovering
    assert c.law == "sfb" and c.params["CTRL_TYPE"] == 2
    x0 = list(v.x[:3])
    dev = []
    v.run_until(lambda: dev.append(math.dist(v.x[:3], x0)) and False, 20.0)
    assert c.law == "sfb"
    assert max(dev) < 0.25  # measured 0.11 m with the 5 cm GPS of compare


def test_sfb_fuzzy_flies_the_step_scenario():
    run = cp.run_scenario("step-xyz", 2, "SFB")
    m = cp.metrics(run, "step-xyz")
    z = m["z"]
    assert 0.5 < z["rise_s"] < 1.2 and z["overshoot_pct"] < 10.0  # measured 0.81 s, 5.5 %
    for ax in ("x", "y"):
        assert 1.5 < m[ax]["rise_s"] < 4.0 and m[ax]["overshoot_pct"] < 30.0  # 3.05 / 2.30 s, 22 / 23 %
    for ax in ("x", "y", "z"):
        assert m[ax]["ss_err"] < 0.15 and m[ax]["sat_s"] == 0
    assert "SFB" in cp.table("step-xyz", [(run, m)])


def test_ctrl_type_2_is_announced_and_refused_without_a_design(hovering):
    v, c = hovering
    c.params.set("CTRL_TYPE", 0)
    v.run_for(0.5)
    assert c.law == "pid"
    sfb, c.sfb = c.sfb, None
    try:
        with pytest.raises(Exception, match="SFB-Fuzzy"):
            c.params.set("CTRL_TYPE", 2)
        assert c.params["CTRL_TYPE"] == 0
    finally:
        c.sfb = sfb
    c.params.set("CTRL_TYPE", 2)
    v.run_for(0.5)
    assert c.law == "sfb"
