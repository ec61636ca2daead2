"""Servo and relay events: ArduPilot's repeat timing and channel ownership."""

from __future__ import annotations

from autopilot import servo_relay as sr


def test_set_servo_refuses_motor_channels():
    s = sr.ServoRelay(reserved_channels={1, 2, 3, 4})
    assert s.set_servo(2, 1900) == "ServoRelayEvent: Channel 2 is already in use"
    assert s.set_servo(6, 1900) is None
    assert s.outputs_us()[6] == 1900 and 2 not in s.outputs_us()


def test_repeat_servo_toggles_with_half_cycle_and_ends_at_trim():
    s = sr.ServoRelay()
    s.repeat_servo(7, 1900, count=3, cycle_s=2.0, now_us=0)
    seen = []
    for t_ms in range(0, 8000, 20):
        s.update(t_ms * 1000)
        seen.append((t_ms, s.pwm[7]))
    changes = [(t, v) for (t, v), (_, prev) in zip(seen[1:], seen) if v != prev]
    assert seen[0] == (0, 1900)
    assert changes == [(1000, 1500), (2000, 1900), (3000, 1500), (4000, 1900), (5000, 1500)]
    assert not s.repeating


def test_repeat_forever_and_set_servo_cancels():
    s = sr.ServoRelay()
    s.repeat_servo(9, 1100, count=-1, cycle_s=0.2, now_us=0)
    s.update(10_000_000)
    assert s.repeating
    s.set_servo(9, 1234)
    s.update(20_000_000)
    assert s.pwm[9] == 1234 and not s.repeating


def test_relays_show_on_their_servo_channels():
    s = sr.ServoRelay()
    assert sr.RELAY_SERVO_BASE not in s.outputs_us()  # a relay never commanded is not shown
    s.set_relay(0, 1)
    s.set_relay(2, 2)
    out = s.outputs_us()
    assert out[13] == 2000 and 14 not in out and out[15] == 2000
    s.set_relay(1, 0)
    assert s.outputs_us()[14] == 1000
    s.repeat_relay(1, count=2, cycle_s=1.0, now_us=0)
    states = []
    for t_ms in range(0, 3000, 250):
        s.update(t_ms * 1000)
        states.append(s.relay[1])
    assert states == [True, True, False, False, True, True, False, False, False, False, False, False]
    assert s.set_relay(9, 1).startswith("Relay 9 does not exist")
    assert s.set_servo(13, 1500).startswith("ServoRelayEvent: Channel 13 is already in use")
