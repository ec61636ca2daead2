"""CanMirror: a sink that mirrors the vehicle's actuator outputs onto a DroneCAN bus.

It observes and never steers: nothing it receives is acted on, and no bus failure is
raised into the flight loop (failures are counted in ``errors``; ``last_error`` says what
happened). The bus is injected, so the mirror is built without a network; see
:func:`autopilot.can_mirror.buses.open_bus`.
"""

from __future__ import annotations

import math
import queue
from collections.abc import Sequence

import can

from autopilot.can_mirror import encoding as enc

SEND_ERRORS = (can.CanError, OSError, BufferError, queue.Full)


class _RateGate:
    """Decimates calls to ``rate_hz`` in simulated time: due at t0 + n / rate_hz (up to
    EARLY_US early counts as on time, so microsecond jitter of the call times loses nothing);
    restarts its phase when time goes back or a whole period was missed."""

    EARLY_US = 50.0

    def __init__(self, rate_hz: float) -> None:
        self.set_rate(rate_hz)

    def set_rate(self, rate_hz: float) -> None:
        self.period_us = 1e6 / rate_hz
        self._t0: int | None = None
        self._n = 0
        self._last = 0

    def due(self, now_us: int) -> bool:
        if self._t0 is None or now_us < self._last:
            self._t0, self._n, self._last = now_us, 1, now_us
            return True
        self._last = now_us
        next_due = self._t0 + self._n * self.period_us
        if now_us + min(self.EARLY_US, 0.1 * self.period_us) < next_due:
            return False
        if now_us - next_due >= self.period_us:
            self._t0, self._n = now_us, 1
        else:
            self._n += 1
        return True


class CanMirror:
    """Publishes motor outputs as uavcan.equipment.esc.RawCommand and servo outputs as
    uavcan.equipment.actuator.ArrayCommand at ``esc_rate_hz``, and NodeStatus at
    ``status_rate_hz``, from DroneCAN node ``node_id``, all in simulated time.

    Bus load is the worst case of :func:`autopilot.can_mirror.encoding.frame_bits` (bit
    stuffing included) at ``bitrate``; ``esc_rate_hz`` is capped so that the load of the
    configured layout (``motors`` ESCs, ``servos`` actuators) plus NodeStatus stays under
    50 %. Four ESCs at 400 Hz and NodeStatus at 1 Hz: (400 + 1) x 160 bits = 64 160 bit/s,
    a load of 0.06416. The layout follows the channel counts given to :meth:`publish`.

    The vehicle calls :meth:`publish` at its mixer rate and :meth:`tick` at any rate of at
    least ``status_rate_hz`` (tick also drains received frames with :meth:`poll`).
    :meth:`close` shuts the bus down.
    """

    MAX_BUS_LOAD = 0.5

    def __init__(
        self,
        bus: can.BusABC,
        node_id: int = 10,
        esc_rate_hz: float = 400,
        status_rate_hz: float = 1,
        *,
        motors: int = 4,
        servos: int = 0,
        first_servo_id: int = 1,
        bitrate: int = 1_000_000,
        send_timeout_s: float = 0.0,
    ) -> None:
        for name, value in (("esc_rate_hz", esc_rate_hz), ("status_rate_hz", status_rate_hz), ("bitrate", bitrate)):
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not (math.isfinite(value) and value > 0)
            ):
                raise ValueError(f"CanMirror {name} must be a positive number, got {value!r}")
        if not 0 <= motors <= enc.MAX_ESCS:
            raise ValueError(f"CanMirror motors must be 0..{enc.MAX_ESCS}, got {motors!r}")
        if servos < 0 or first_servo_id < 0 or first_servo_id + servos - 1 > enc.MAX_ACTUATOR_ID:
            raise ValueError(
                f"CanMirror servos {servos} from actuator id {first_servo_id} do not fit ids 0..{enc.MAX_ACTUATOR_ID}"
            )
        self._bus = bus
        self._encoder = enc.TransferEncoder(node_id)
        self._decoder = enc.TransferDecoder()
        self.bitrate = bitrate
        self.requested_esc_rate_hz = float(esc_rate_hz)
        self.status_rate_hz = float(status_rate_hz)
        self.first_servo_id = first_servo_id
        self.send_timeout_s = send_timeout_s
        self._status_gate = _RateGate(self.status_rate_hz)
        self._esc_gate = _RateGate(self.requested_esc_rate_hz)
        self._layout = (-1, -1)
        self._cycle_bits = 0
        self._status_bits = enc.transfer_bits(enc.frames_of(enc.node_status(0), 1, 0, enc.PRIORITY_NODE_STATUS))
        self.esc_rate_hz = self.requested_esc_rate_hz
        self.max_esc_rate_hz = math.inf
        self._set_layout(motors, servos)
        # state the owner may set
        self.health_warning = False  # report HEALTH_WARNING in NodeStatus
        self.vendor_status_code = 0  # NodeStatus vendor_specific_status_code (uint16)
        # counters
        self.frames_sent = 0
        self.listeners: list = []  # fn(can.Message) for every frame sent or received (MAVCAN)
        self.transfers_sent: dict[str, int] = {}
        self.errors = 0
        self.last_error = ""
        self.frames_received = 0
        self.foreign_frames = 0
        self.malformed_frames = 0
        self.node_id_conflicts = 0
        self.last_rx_problem = ""
        self.foreign_nodes: set[int] = set()
        self._errors_at_last_status = 0

    # -- configuration ------------------------------------------------------------------------
    @property
    def node_id(self) -> int:
        return self._encoder.node_id

    @node_id.setter
    def node_id(self, value: int) -> None:
        self._encoder.node_id = value

    @property
    def rate_capped(self) -> bool:
        """True when ``esc_rate_hz`` is below the requested rate because of the load cap."""
        return self.esc_rate_hz < self.requested_esc_rate_hz

    @property
    def layout(self) -> tuple[int, int]:
        """(motors, servos) the bus load is computed for."""
        return self._layout

    def _set_layout(self, motors: int, servos: int) -> None:
        if (motors, servos) == self._layout:
            return
        self._layout = (motors, servos)
        bits = 0
        if motors:
            bits += enc.transfer_bits(enc.frames_of(enc.raw_command([0.0] * motors), 1, 0, enc.PRIORITY_ESC))
        for m in enc.array_commands([0.0] * servos, self.first_servo_id):
            bits += enc.transfer_bits(enc.frames_of(m, 1, 0, enc.PRIORITY_ACTUATOR))
        self._cycle_bits = bits
        budget = self.MAX_BUS_LOAD * self.bitrate - self.status_rate_hz * self._status_bits
        if bits == 0:
            self.max_esc_rate_hz = math.inf
        else:
            top = math.floor(budget / bits)
            if top * bits >= budget:  # strictly under the cap
                top -= 1
            if top < 1:
                raise ValueError(
                    f"{motors} ESCs and {servos} servos need {bits} bits per cycle: not even "
                    f"1 Hz fits under {self.MAX_BUS_LOAD:.0%} of {self.bitrate} bit/s"
                )
            self.max_esc_rate_hz = float(top)
        rate = min(self.requested_esc_rate_hz, self.max_esc_rate_hz)
        if rate != self.esc_rate_hz:
            self.esc_rate_hz = rate
            self._esc_gate.set_rate(rate)

    def bus_load(self, esc_rate_hz: float | None = None) -> float:
        """Worst-case fraction of the bus used at ``esc_rate_hz`` (default: the capped rate)
        for the current layout, NodeStatus included."""
        rate = self.esc_rate_hz if esc_rate_hz is None else esc_rate_hz
        return (rate * self._cycle_bits + self.status_rate_hz * self._status_bits) / self.bitrate

    # -- publishing -----------------------------------------------------------------------------
    def publish(self, now_us: int, motors: Sequence[float] | None, servos: Sequence[float] | None = None) -> bool:
        """Mirror the outputs at ``now_us`` (simulated microseconds) if a cycle is due:
        motors as thrust fractions 0..1, servos as -1..1 (None or empty: not sent).
        Returns True if anything was handed to the bus. Never raises for bus failures."""
        n_m = 0 if motors is None else len(motors)
        n_s = 0 if servos is None else len(servos)
        if n_m == n_s == 0:
            return False
        if (n_m, n_s) != self._layout:
            try:
                self._set_layout(n_m, n_s)
            except ValueError as exc:
                self._error(f"layout {n_m} motors / {n_s} servos: {exc}")
                return False
        if not self._esc_gate.due(now_us):
            return False
        sent = False
        try:
            if n_m:
                sent |= self._send(enc.raw_command(motors), enc.PRIORITY_ESC, now_us)
            if n_s:
                for m in enc.array_commands(servos, self.first_servo_id):
                    sent |= self._send(m, enc.PRIORITY_ACTUATOR, now_us)
        except enc.EncodingError as exc:
            self._error(f"cannot encode outputs at t={now_us} us: {exc}")
        return sent

    def publish_actuators(self, now_us: int, values: dict[int, float]) -> bool:
        """Mirror extra actuators (DroneCAN actuator id -> -1..1), e.g. the servo and relay
        outputs a mission sets; the caller paces it (50 Hz, ArduPilot's servo-event rate).
        Returns True if anything was handed to the bus. Never raises for bus failures."""
        if not values:
            return False
        sent = False
        try:
            for m in enc.sparse_array_commands(values):
                sent |= self._send(m, enc.PRIORITY_ACTUATOR, now_us)
        except enc.EncodingError as exc:
            self._error(f"cannot encode actuators at t={now_us} us: {exc}")
        return sent

    def tick(self, now_us: int) -> bool:
        """Drain received frames (:meth:`poll`) and send NodeStatus if one is due: uptime in
        whole simulated seconds, health WARNING if ``health_warning`` is set or a bus error
        happened since the last NodeStatus, mode OPERATIONAL, ``vendor_status_code``.
        Returns True if NodeStatus was handed to the bus."""
        self.poll()
        if not self._status_gate.due(now_us):
            return False
        warn = self.health_warning or self.errors > self._errors_at_last_status
        self._errors_at_last_status = self.errors
        try:
            msg = enc.node_status(
                now_us // 1_000_000,
                enc.HEALTH_WARNING if warn else enc.HEALTH_OK,
                enc.MODE_OPERATIONAL,
                self.vendor_status_code,
            )
        except enc.EncodingError as exc:
            self._error(f"cannot encode NodeStatus: {exc}")
            return False
        return self._send(msg, enc.PRIORITY_NODE_STATUS, now_us)

    def _send(self, message, priority: int, now_us: int) -> bool:
        name = enc.dronecan.get_dronecan_data_type(message).full_name
        frames = self._encoder.encode(message, priority)
        ts = now_us / 1e6
        for i, f in enumerate(frames):
            msg = can.Message(arbitration_id=f.can_id, is_extended_id=True, data=f.data, timestamp=ts)
            try:
                self._bus.send(msg, timeout=self.send_timeout_s)
            except SEND_ERRORS as exc:
                self._error(
                    f"sending {name} frame {i + 1}/{len(frames)} at t={now_us} us failed: {type(exc).__name__}: {exc}"
                )
                return False  # the rest of this transfer is useless without this frame
            self.frames_sent += 1
            for fn in self.listeners:
                fn(msg)
        self.transfers_sent[name] = self.transfers_sent.get(name, 0) + 1
        return True

    def _error(self, text: str) -> None:
        self.errors += 1
        self.last_error = text

    # -- receiving (observed only) ------------------------------------------------------------
    def poll(self, max_frames: int = 1000) -> int:
        """Drain up to ``max_frames`` received frames without blocking; count frames of other
        nodes (``foreign_frames``), frames that are not valid DroneCAN (``malformed_frames``) and
        frames from our own node id (``node_id_conflicts``). Nothing is acted on. Returns the
        number of frames drained."""
        n = 0
        while n < max_frames:
            try:
                msg = self._bus.recv(timeout=0)
            except SEND_ERRORS as exc:
                self._error(f"receive failed: {type(exc).__name__}: {exc}")
                break
            if msg is None:
                break
            n += 1
            self.frames_received += 1
            for fn in self.listeners:
                fn(msg)
            before = self._decoder.malformed
            self._decoder.feed_message(msg)
            if self._decoder.malformed > before:
                self.malformed_frames += 1
                self.last_rx_problem = self._decoder.last_problem
                continue
            self.foreign_frames += 1
            source = msg.arbitration_id & 0x7F
            if source == self.node_id:
                self.node_id_conflicts += 1
                self.last_rx_problem = f"frame 0x{msg.arbitration_id:08X} from our own node id {source}"
            elif source:
                self.foreign_nodes.add(source)
        return n

    def close(self) -> None:
        """Shut the bus down (the mirror owns the bus it was given)."""
        try:
            self._bus.shutdown()
        except SEND_ERRORS as exc:
            self._error(f"bus shutdown failed: {exc}")
