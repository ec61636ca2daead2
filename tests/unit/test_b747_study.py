"""The seed-study module's interface (`python -m autopilot compare --plant b747`)."""
from __future__ import annotations

import os

from autopilot.vehicles.b747 import study as study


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


def test_with_surface_limits_the_seed_gain_sits_on_the_rudder_stop_and_still_recovers():
    import numpy as np
    from plants.b747 import seed
    r = study.limited_free_response(np.array(seed.SEED_K_PP), horizon_s=30.0)
    at_stop = np.mean(np.abs(r.u[:, 1]) >= seed.SEED_003.rudder_max_rad * 0.999) * 30.0
    assert at_stop > 2.0                                 # the seed's gain asks 2.73 rad of rudder
    assert abs(r.x[-1, 0]) < 0.2                         # v has come most of the way back from 1 m/s
