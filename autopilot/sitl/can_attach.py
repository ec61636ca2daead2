"""Attach the DroneCAN mirror (a sink) to any vehicle: motors as RawCommand, servos as
actuator ArrayCommand, NodeStatus at 1 Hz, all in simulated time."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from autopilot.params import ParamSpec, int_spec


def can_params(rate_hz: int = 400) -> list[ParamSpec]:
    """CAN_NODE_ID and CAN_ESC_RATE, for the vehicle's parameter table."""
    return [
        int_spec("CAN_NODE_ID", 10, 1, 127, "DroneCAN node id of the actuator mirror"),
        ParamSpec("CAN_ESC_RATE", rate_hz, 1, 400, "Hz", "actuator command rate (capped to the bus)", integer=True),
    ]


AUX_RATE_HZ = 50


def aux_actuators(stack) -> dict[int, float]:
    """The servo/relay outputs a mission or command set (channels past the vehicle's own
    outputs) as DroneCAN actuator id = SERVO channel, command (PWM - 1500) / 500."""
    own = len(stack.outputs)
    return {ch: (us - 1500) / 500.0 for ch, us in stack.servo_relay.outputs_us().items() if ch > own}


def attach_can_mirror(
    vehicle,
    bus,
    rate_hz: int,
    motors: Callable[[], Sequence[float]] | None = None,
    servos: Callable[[], Sequence[float]] | None = None,
):
    """Mirror `motors()` (thrust fractions 0..1) and `servos()` (-1..1) on `bus` from a
    task at `rate_hz`; returns the CanMirror (kept as `vehicle.can_mirror`)."""
    from autopilot.can_mirror.mirror import CanMirror

    p = vehicle.params
    n_m = len(motors()) if motors else 0
    n_s = len(servos()) if servos else 0
    mirror = CanMirror(bus, node_id=int(p["CAN_NODE_ID"]), esc_rate_hz=p["CAN_ESC_RATE"], motors=n_m, servos=n_s)
    p.subscribe("CAN_NODE_ID", lambda n, v: setattr(mirror, "node_id", int(v)))
    vehicle.add_task(
        "can",
        rate_hz,
        lambda now_us: mirror.publish(now_us, motors() if motors else None, servos() if servos else None),
    )
    vehicle.add_task("can_status", 50, mirror.tick)
    stack = getattr(vehicle, "stack", None)
    if stack is not None and hasattr(stack, "servo_relay"):
        vehicle.add_task("can_aux", AUX_RATE_HZ, lambda now_us: mirror.publish_actuators(now_us, aux_actuators(stack)))
    vehicle.can_mirror = mirror
    return mirror
