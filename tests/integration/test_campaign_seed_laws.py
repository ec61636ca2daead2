"""Campaign cases issue 17 added: the quadcopter's SFB-Fuzzy (CTRL_TYPE 2) as a campaign
controller, and DORA's study-loop scenario with its weights and study-only PS_ plant factors."""

from __future__ import annotations

import pytest

from autopilot.campaign import scenarios as sc
from autopilot.campaign.runner import run_case
from autopilot.campaign.spec import SpecError, parse_spec
from autopilot.vehicles.dora.campaign_study import INVENTED, factors_of, scaled_params
from plants.dora.seed import SEED_001

STEP = {"plant": "quadcopter", "scenario": "step-xyz", "seed": 1, "params": {}}


def test_sfb_is_a_quadcopter_campaign_controller_that_flies_its_own_law():
    assert "sfb" in sc.controllers("quadcopter")
    assert sc.controller_params("quadcopter", "sfb") == {"CTRL_TYPE": 2}
    sfb = run_case({**STEP, "controller": "sfb"})
    pid = run_case({**STEP, "controller": "pid"})
    assert sfb["status"] == "ok", sfb["error"]
    m = sfb["metrics"]
    assert 0.0 < m["x_rise_s"] < 10.0 and m["z_overshoot_pct"] < 60.0  # it reaches the 0.4 m steps
    assert m["x_rise_s"] != pid["metrics"]["x_rise_s"]  # and it is not the PID


def test_dora_study_case_scales_an_invented_value_and_refuses_it_on_the_vehicle():
    p = scaled_params(factors_of({"PS_WHICH": 1, "PS_FACTOR": 1.5}))
    assert list(INVENTED)[0] == "PS_MASS" and p.mass_kg == pytest.approx(1.5 * SEED_001.mass_kg)
    assert p.iz_kgm2 == SEED_001.iz_kgm2
    r = run_case(
        {"plant": "dora", "controller": "obs3", "scenario": "wind-hover-20s", "seed": 1, "params": {"PS_MASS": 1.5}}
    )
    assert r["status"] == "failed" and "study-*" in r["error"]


def test_a_spec_may_sweep_the_study_factors_but_not_outside_their_range(tmp_path):
    good = tmp_path / "g.toml"
    good.write_text(
        '[campaign]\nname = "s"\n[axes]\nplant = ["dora"]\ncontroller = ["obs3"]\n'
        'scenario = ["study-wind-hover-300s"]\nseed = [1]\nPS_WHICH = [0, 9]\nPS_FACTOR = [0.5, 1.5]\n'
    )
    assert len(parse_spec(good.read_text(), str(good)).cases()) == 4
    bad = tmp_path / "b.toml"
    bad.write_text(good.read_text().replace("PS_FACTOR = [0.5, 1.5]", "PS_FACTOR = [50]"))
    with pytest.raises(SpecError, match="PS_FACTOR"):
        parse_spec(bad.read_text(), str(bad))
