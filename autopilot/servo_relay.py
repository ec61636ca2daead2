"""Servo and relay outputs set by DO_SET_SERVO / DO_REPEAT_SERVO / DO_SET_RELAY /
DO_REPEAT_RELAY, with ArduPilot's AP_ServoRelayEvents timing (read, not copied): a repeat runs
`count` full cycles; each half cycle (cycle time / 2) the output flips, the servo between the
commanded PWM and its trim, the relay between on and off, starting at once with the commanded
value (servo) or a toggle (relay). Count -1 repeats for ever. One repeat runs at a time; a new
one, or a DO_SET_SERVO on the repeating channel, replaces it.

A servo channel that drives a motor (or a surface) belongs to the vehicle and is refused,
as ArduPilot refuses a channel whose SERVOn_FUNCTION is not 0 ("ServoRelayEvent: Channel N is
already in use"). Relays are GPIO pins on ArduPilot; here relay n is also shown on servo
channel RELAY_SERVO_BASE + n at 2000 us (on) / 1000 us (off) so that it appears in
SERVO_OUTPUT_RAW and on the DroneCAN mirror (a documented deviation).
"""

from __future__ import annotations

from dataclasses import dataclass

CHANNELS = 16
RELAYS = 4
RELAY_SERVO_BASE = 13  # relay 0 -> SERVO13 ... relay 3 -> SERVO16
RELAY_ON_US, RELAY_OFF_US = 2000, 1000
TRIM_US = 1500  # SERVOn_TRIM default
UPDATE_PERIOD_US = 20_000  # ArduCopter runs update_events at 50 Hz


@dataclass
class _Repeat:
    kind: str  # "servo" or "relay"
    channel: int  # servo 1..16, relay 0..3
    pwm: int
    remaining: int  # half cycles left (negative: for ever)
    half_us: int
    next_us: int


class ServoRelay:
    """Outputs of the free channels (PWM in us, 0 = never set) and relays (bool)."""

    def __init__(self, reserved_channels: set[int] | frozenset[int] = frozenset()) -> None:
        self.reserved = set(reserved_channels)
        self.pwm = [0] * (CHANNELS + 1)  # index = channel number; 0 unused
        self.relay = [False] * RELAYS
        self.relays_used: set[int] = set()  # relays commanded at least once (shown from then on)
        self._repeat: _Repeat | None = None

    def _free(self, channel: int) -> str | None:
        if not 1 <= channel <= CHANNELS:
            return f"ServoRelayEvent: Channel {channel} does not exist"
        if channel in self.reserved:
            return f"ServoRelayEvent: Channel {channel} is already in use"
        if channel >= RELAY_SERVO_BASE and channel - RELAY_SERVO_BASE < RELAYS:
            return f"ServoRelayEvent: Channel {channel} is already in use (relay {channel - RELAY_SERVO_BASE})"
        return None

    def set_servo(self, channel: int, pwm: int) -> str | None:
        """DO_SET_SERVO; returns the refusal text or None."""
        why = self._free(channel)
        if why:
            return why
        r = self._repeat
        if r is not None and r.kind == "servo" and r.channel == channel:
            self._repeat = None
        self.pwm[channel] = int(pwm)
        return None

    def repeat_servo(self, channel: int, pwm: int, count: int, cycle_s: float, now_us: int) -> str | None:
        why = self._free(channel)
        if why:
            return why
        self._repeat = _Repeat(
            "servo", channel, int(pwm), 2 * count if count > 0 else -2, max(1, int(round(cycle_s * 1e6 / 2))), now_us
        )
        self.update(now_us)
        return None

    def set_relay(self, relay: int, setting: int) -> str | None:
        """DO_SET_RELAY: 0 off, 1 on, 2 toggle."""
        if not 0 <= relay < RELAYS:
            return f"Relay {relay} does not exist (0..{RELAYS - 1})"
        r = self._repeat
        if r is not None and r.kind == "relay" and r.channel == relay:
            self._repeat = None
        self.relays_used.add(relay)
        self.relay[relay] = (not self.relay[relay]) if setting == 2 else bool(setting)
        return None

    def repeat_relay(self, relay: int, count: int, cycle_s: float, now_us: int) -> str | None:
        if not 0 <= relay < RELAYS:
            return f"Relay {relay} does not exist (0..{RELAYS - 1})"
        self.relays_used.add(relay)
        self._repeat = _Repeat(
            "relay", relay, 0, 2 * count if count > 0 else -2, max(1, int(round(cycle_s * 1e6 / 2))), now_us
        )
        self.update(now_us)
        return None

    @property
    def repeating(self) -> bool:
        return self._repeat is not None

    def update(self, now_us: int) -> None:
        """Advance a running repeat (call at least every half cycle; 50 Hz as ArduCopter)."""
        r = self._repeat
        while r is not None and now_us >= r.next_us:
            if r.kind == "servo":
                self.pwm[r.channel] = TRIM_US if r.remaining % 2 else r.pwm
            else:
                self.relay[r.channel] = not self.relay[r.channel]
            r.next_us += r.half_us
            if r.remaining > 0:
                r.remaining -= 1
                if r.remaining == 0:
                    self._repeat = None
                    return
            else:
                r.remaining = -1 if r.remaining == -2 else -2  # flip the low bit, for ever

    def outputs_us(self) -> dict[int, int]:
        """Every channel this module drives: servo channels set so far and the mirrors of the
        relays commanded so far."""
        out = {ch: us for ch, us in enumerate(self.pwm) if ch and us}
        for i in sorted(self.relays_used):
            out[RELAY_SERVO_BASE + i] = RELAY_ON_US if self.relay[i] else RELAY_OFF_US
        return out
