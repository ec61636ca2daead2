from autopilot.sitl.pacer import Pacer


def test_pacer_as_fast_as_possible_never_sleeps_or_counts():
    p = Pacer(0)
    p.pace(10_000_000)
    assert p.overruns == 0


def test_pacer_counts_an_overrun_when_the_simulation_falls_behind(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr("autopilot.sitl.pacer.time.monotonic", lambda: clock[0])
    slept = []
    monkeypatch.setattr("autopilot.sitl.pacer.time.sleep", lambda s: slept.append(s))
    p = Pacer(10.0)
    p.reset(0)
    p.pace(1_000_000)  # 1 s of sim at 10x is 0.1 s of wall: sleep 0.1 s
    assert slept == [0.1] or abs(slept[0] - 0.1) < 1e-9
    clock[0] += 0.3  # the host stalls 0.3 s wall; sim advanced 0.1 s wall-worth
    p.pace(2_000_000)
    assert p.overruns == 1
