"""A 3S LiPo pack: open-circuit voltage falls linearly with charge used, sag from internal
resistance; current from motor thrust. Assumed values (no seed gives a battery)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Battery:
    """Full and empty open-circuit volts, capacity, internal resistance, idle current and the
    current at full thrust of every motor (thrust_a per motor at fraction 1); used_mah so far."""

    full_v: float = 12.6
    empty_v: float = 10.5
    capacity_mah: float = 5000.0
    resistance_ohm: float = 0.02
    idle_a: float = 0.4
    thrust_a: float = 8.5
    used_mah: float = field(default=0.0, init=False)

    def current_a(self, motor_thrust_fracs) -> float:
        """Roughly 10 A at this airframe's hover (4 x 0.44 thrust fraction)."""
        return self.idle_a + self.thrust_a * sum(max(m, 0.0) ** 1.5 for m in motor_thrust_fracs)

    def step(self, current_a: float, dt_s: float) -> float:
        """Draw current for dt_s; returns the terminal voltage."""
        self.used_mah += current_a * dt_s / 3.6
        frac = min(self.used_mah / self.capacity_mah, 1.0)
        return self.full_v - (self.full_v - self.empty_v) * frac - self.resistance_ohm * current_a
