"""MAVLink link to one ArduPilot vehicle: connect, GCS heartbeat, watchdog, commands.

No threads: every wait loop goes through :meth:`VehicleLink.recv`, which calls
:meth:`VehicleLink.tick` to send the GCS HEARTBEAT once per second of *vehicle* time (from
the time_boot_ms the vehicle sends; wall time until it has), detect a lost link and enforce
the command's overall deadline.

Off the happy path: every request is retried with back-off (``Backoff``), COMMAND_LONG with
``confirmation`` incremented per retry; answers that do not match what is awaited (stale,
duplicated, for another GCS) are ignored by the waits' conditions. The link counts as lost
after ``link_timeout`` wall seconds without a vehicle HEARTBEAT (MAVLink's connection rule):
on a very lossy link at speedup 1 raise ``--link-timeout``, since 5 HEARTBEATs in a row are
lost 3 % of the time at 50 % loss.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable

os.environ["MAVLINK20"] = "1"

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

from gcs_tools.errors import (  # noqa: E402
    CommandNoAckError,
    CommandRefusedError,
    GcsError,
    LinkLostError,
    NoVehicleError,
    OverallTimeoutError,
)

DEFAULT_URL = "udpin:0.0.0.0:14550"
DEFAULT_SOURCE_SYSTEM = 255
DEFAULT_SOURCE_COMPONENT = mavlink.MAV_COMP_ID_MISSIONPLANNER
DEFAULT_TARGET_SYSTEM = 1
DEFAULT_TARGET_COMPONENT = 1
DEFAULT_LINK_TIMEOUT_S = 5.0
GCS_HEARTBEAT_PERIOD_S = 1.0  # of vehicle time (FS_GCS_TIMEOUT counts simulated seconds)
COMMAND_ATTEMPTS = 8  # at 50 % loss both ways a try succeeds 1 in 4: 0.75^8 = 10 %

COPTER_MODES = dict(mavutil.mode_mapping_acm)
COPTER_MODE_NUMBERS = {name: number for number, name in COPTER_MODES.items()}
MODE_AUTO = COPTER_MODE_NUMBERS["AUTO"]
MODE_GUIDED = COPTER_MODE_NUMBERS["GUIDED"]
COPTER_TYPES = frozenset(
    t for t, table in mavutil.AP_MAV_TYPE_MODE_MAP_DEFAULT.items() if table is mavutil.mode_mapping_acm
)


def mode_numbers(mav_type: int | None) -> dict[str, int]:
    """ArduPilot mode name -> number for a HEARTBEAT type (copter names if unknown)."""
    table = mavutil.AP_MAV_TYPE_MODE_MAP_DEFAULT.get(mav_type, mavutil.mode_mapping_acm)
    return {name: number for number, name in table.items()}


Message = mavlink.MAVLink_message
Hook = Callable[[Message], None]

# Results after which repeating the same command later may succeed.
RETRYABLE_RESULTS = frozenset({mavlink.MAV_RESULT_TEMPORARILY_REJECTED, mavlink.MAV_RESULT_FAILED})


def enum_name(enum: str, value: int) -> str:
    """Symbolic name of ``value`` in MAVLink enum ``enum`` (e.g. MAV_RESULT_FAILED)."""
    entry = mavlink.enums.get(enum, {}).get(value)
    if entry is None or entry.name.endswith("_ENUM_END"):
        return f"{enum}({value})"
    return entry.name


def command_name(command: int) -> str:
    """Short MAV_CMD name without the prefix, e.g. NAV_TAKEOFF."""
    name = enum_name("MAV_CMD", command)
    return name[len("MAV_CMD_") :] if name.startswith("MAV_CMD_") else name


def mode_name(heartbeat: Message) -> str:
    """Flight mode name from a HEARTBEAT (copter names for ArduPilot vehicles)."""
    return mavutil.mode_string_v10(heartbeat)


class Backoff:
    """Timeouts for one request: ``first`` wall seconds, times ``factor`` per retry, at most
    ``cap``; ``attempts`` tries in all (None: until the overall deadline)."""

    def __init__(self, first: float = 0.4, factor: float = 1.5, cap: float = 2.0, attempts: int | None = None):
        if first <= 0 or factor < 1 or cap < first:
            raise ValueError("back-off needs first > 0, factor >= 1, cap >= first")
        self.first, self.factor, self.cap, self.attempts = first, factor, cap, attempts
        self.tries = 0
        self.wait = first

    def next(self) -> float | None:
        """The timeout for the next try, or None when the tries are used up."""
        if self.attempts is not None and self.tries >= self.attempts:
            return None
        wait = self.first if self.tries == 0 else min(self.wait * self.factor, self.cap)
        self.tries += 1
        self.wait = wait
        return wait

    def reset(self) -> None:
        self.tries = 0
        self.wait = self.first


class VehicleClock:
    """Vehicle time (seconds since boot) from received time_boot_ms, extrapolated.

    The rate of vehicle time against wall time (the SITL speedup) is estimated
    from the samples, so :meth:`now` advances smoothly between messages.
    Extrapolation stops ``max_extrapolation_s`` vehicle seconds after the last
    sample so a paused vehicle does not run away.
    """

    def __init__(self, max_extrapolation_s: float = 0.3, window_s: float = 2.0):
        self.max_extrapolation_s = max_extrapolation_s
        self.window_s = window_s
        self._samples: list[tuple[float, float]] = []  # (wall, vehicle)

    @property
    def valid(self) -> bool:
        return bool(self._samples)

    @property
    def last_sample_s(self) -> float | None:
        return self._samples[-1][1] if self._samples else None

    def update(self, time_boot_ms: int, wall: float | None = None) -> None:
        wall = time.monotonic() if wall is None else wall
        vehicle = time_boot_ms / 1000.0
        if self._samples and vehicle < self._samples[-1][1]:
            if self._samples[-1][1] - vehicle > 1.0:
                self._samples.clear()  # the vehicle rebooted
            else:
                return  # out-of-order or an older stream's stamp
        self._samples.append((wall, vehicle))
        while len(self._samples) > 2 and wall - self._samples[0][0] > self.window_s:
            self._samples.pop(0)

    def speedup(self) -> float:
        """Vehicle seconds per wall second over the recent window (1.0 if unknown)."""
        if len(self._samples) < 2:
            return 1.0
        (w0, v0), (w1, v1) = self._samples[0], self._samples[-1]
        if w1 - w0 < 0.05 or v1 <= v0:
            return 1.0
        return (v1 - v0) / (w1 - w0)

    def now(self, wall: float | None = None) -> float | None:
        """Estimated current vehicle time in seconds, or None before any sample."""
        if not self._samples:
            return None
        wall = time.monotonic() if wall is None else wall
        last_wall, last_vehicle = self._samples[-1]
        ahead = max(0.0, wall - last_wall) * self.speedup()
        return last_vehicle + min(ahead, self.max_extrapolation_s)


def open_connection(url: str, source_system: int, source_component: int):
    """pymavlink's connection for ``url`` (ardupilotmega dialect); ValueError if it cannot open."""
    try:
        return mavutil.mavlink_connection(
            url, source_system=source_system, source_component=source_component, dialect="ardupilotmega"
        )
    except (OSError, ValueError, ImportError) as exc:
        raise ValueError(f"cannot open connection {url!r}: {exc}") from exc


class VehicleLink:
    """A pymavlink connection bound to one target vehicle (sysid/compid)."""

    def __init__(
        self,
        url: str = DEFAULT_URL,
        *,
        source_system: int = DEFAULT_SOURCE_SYSTEM,
        source_component: int = DEFAULT_SOURCE_COMPONENT,
        target_system: int = DEFAULT_TARGET_SYSTEM,
        target_component: int = DEFAULT_TARGET_COMPONENT,
        link_timeout: float = DEFAULT_LINK_TIMEOUT_S,
    ):
        for label, value in (
            ("source system", source_system),
            ("target system", target_system),
        ):
            if not 1 <= value <= 255:
                raise ValueError(f"{label} must be 1..255, got {value}")
        for label, value in (
            ("source component", source_component),
            ("target component", target_component),
        ):
            if not 0 <= value <= 255:
                raise ValueError(f"{label} must be 0..255, got {value}")
        if link_timeout <= 0:
            raise ValueError(f"link timeout must be positive, got {link_timeout}")
        self.url = url
        self.source_system = source_system
        self.source_component = source_component
        self.target_system = target_system
        self.target_component = target_component
        self.link_timeout = link_timeout
        self.master = open_connection(url, source_system, source_component)
        self.hooks: list[Hook] = []
        self.last: dict[str, Message] = {}
        self.heartbeat: Message | None = None
        self.clock = VehicleClock()
        self.deadline: float | None = None
        self.deadline_what = "command"
        self._deadline_seconds = 0.0
        self._last_gcs_heartbeat: float | None = None  # wall s of the last one sent
        self._last_gcs_heartbeat_vehicle_s: float | None = None  # vehicle s of the last one
        self._last_vehicle_heartbeat: float | None = None  # wall s of the last vehicle HEARTBEAT

    # -- lifecycle -----------------------------------------------------------------

    def close(self) -> None:
        self.master.close()

    def __enter__(self) -> VehicleLink:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    @property
    def mav(self) -> mavlink.MAVLink:
        """The encoder; its ``*_send`` methods transmit to the vehicle."""
        return self.master.mav

    def set_deadline(self, seconds: float | None, what: str = "command") -> None:
        """Make every later wait raise OverallTimeoutError after ``seconds`` wall s."""
        if seconds is None:
            self.deadline = None
            return
        if seconds <= 0:
            raise ValueError(f"timeout must be positive, got {seconds}")
        self._deadline_seconds = seconds
        self.deadline = time.monotonic() + seconds
        self.deadline_what = what

    def backoff(self, first: float = 0.4, cap: float = 2.0, attempts: int | None = None) -> Backoff:
        """A Backoff in *vehicle* time: ``first`` and ``cap`` are vehicle seconds at speedup 1
        and shrink with the vehicle's speedup (up to 20x, never below 50 ms of wall time), so
        a vehicle at speedup 10 is not left 4 of its seconds without a retry."""
        k = min(max(self.clock.speedup(), 1.0), 20.0)
        f = max(first / k, 0.05)
        return Backoff(f, 1.5, max(cap / k, f), attempts)

    def remaining(self) -> float | None:
        """Wall seconds left before the deadline, or None without one."""
        if self.deadline is None:
            return None
        return max(0.0, self.deadline - time.monotonic())

    # -- state -------------------------------------------------------------------

    @property
    def connected(self) -> bool:
        return self.heartbeat is not None

    @property
    def armed(self) -> bool:
        hb = self.heartbeat
        return bool(hb and hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)

    @property
    def custom_mode(self) -> int | None:
        return self.heartbeat.custom_mode if self.heartbeat else None

    @property
    def mode(self) -> str:
        return mode_name(self.heartbeat) if self.heartbeat else "UNKNOWN"

    @property
    def is_copter(self) -> bool:
        """True for multirotors (or before the first HEARTBEAT): they take off in GUIDED."""
        return self.heartbeat is None or self.heartbeat.type in COPTER_TYPES

    def mode_number(self, name: str) -> int:
        """The custom mode number of ``name`` for this vehicle's type (Blimp, Plane, ...)."""
        table = mode_numbers(self.heartbeat.type if self.heartbeat else None)
        if name not in table:
            raise GcsError(f"this vehicle ({self.mode_table_name()}) has no {name} mode")
        return table[name]

    def mode_table_name(self) -> str:
        t = self.heartbeat.type if self.heartbeat else None
        return enum_name("MAV_TYPE", t) if t is not None else "unknown type"

    @property
    def guided_mode(self) -> str:
        """The mode that takes position targets: GUIDED, or LOITER on a Blimp (which has none)."""
        table = mode_numbers(self.heartbeat.type if self.heartbeat else None)
        return "GUIDED" if "GUIDED" in table else "LOITER"

    @property
    def landed_state(self) -> int | None:
        ess = self.last.get("EXTENDED_SYS_STATE")
        return ess.landed_state if ess else None

    @property
    def relative_alt_m(self) -> float | None:
        gpi = self.last.get("GLOBAL_POSITION_INT")
        return gpi.relative_alt / 1000.0 if gpi else None

    def vehicle_time_s(self) -> float | None:
        """Estimated vehicle time since boot in seconds (see VehicleClock)."""
        return self.clock.now()

    def is_vehicle_heartbeat(self, msg: Message) -> bool:
        return (
            msg.get_type() == "HEARTBEAT"
            and msg.get_srcSystem() == self.target_system
            and msg.get_srcComponent() == self.target_component
            and msg.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
            and msg.type != mavlink.MAV_TYPE_GCS
        )

    def addressed_to_us(self, msg: Message) -> bool:
        """True unless the message names another GCS as its target."""
        target = getattr(msg, "target_system", 0)
        return target in (0, self.source_system)

    def add_hook(self, hook: Hook) -> None:
        """Call ``hook(msg)`` for every message received from the vehicle."""
        self.hooks.append(hook)

    def remove_hook(self, hook: Hook) -> None:
        if hook in self.hooks:
            self.hooks.remove(hook)

    # -- sending -----------------------------------------------------------------

    def send_heartbeat(self) -> None:
        self.mav.heartbeat_send(
            mavlink.MAV_TYPE_GCS,
            mavlink.MAV_AUTOPILOT_INVALID,
            0,
            0,
            mavlink.MAV_STATE_ACTIVE,
        )
        self._last_gcs_heartbeat = time.monotonic()
        self._last_gcs_heartbeat_vehicle_s = self.clock.now()

    def heartbeat_due(self, now: float | None = None) -> bool:
        """One GCS HEARTBEAT per second of vehicle time; per wall second before the vehicle's
        clock is known. A vehicle at speedup 20 gets 20 per wall second, not one per 20 of
        its seconds (which would trip a 5 s FS_GCS_TIMEOUT)."""
        now = time.monotonic() if now is None else now
        if self._last_gcs_heartbeat is None:
            return True
        vnow, vlast = self.clock.now(now), self._last_gcs_heartbeat_vehicle_s
        if vnow is not None and vlast is not None:
            if vnow < vlast - 1.0:
                return True  # the vehicle rebooted
            return vnow - vlast >= GCS_HEARTBEAT_PERIOD_S
        return now - self._last_gcs_heartbeat >= GCS_HEARTBEAT_PERIOD_S

    def tick(self) -> None:
        """Heartbeat, link watchdog and deadline; call from every wait loop."""
        now = time.monotonic()
        if self.heartbeat_due(now):
            self.send_heartbeat()
        if self._last_vehicle_heartbeat is not None and now - self._last_vehicle_heartbeat > self.link_timeout:
            raise LinkLostError(
                f"link lost: no HEARTBEAT from vehicle {self.target_system} "
                f"for {now - self._last_vehicle_heartbeat:.1f} s"
            )
        if self.deadline is not None and now > self.deadline:
            raise OverallTimeoutError(f"{self.deadline_what} timed out after {self._deadline_seconds:g} s")

    # -- receiving ---------------------------------------------------------------

    def _read_one(self) -> tuple[bool, Message | None]:
        """(bytes were consumed, vehicle message or None)."""
        msg = self.master.recv_msg()
        if msg is None:
            return False, None
        if msg.get_type() == "BAD_DATA" or msg.get_srcSystem() != self.target_system:
            return True, None
        self._note(msg)
        for hook in list(self.hooks):
            hook(msg)
        return True, msg

    def _note(self, msg: Message) -> None:
        mtype = msg.get_type()
        if mtype == "HEARTBEAT":
            if not self.is_vehicle_heartbeat(msg):
                return
            first = self.heartbeat is None
            self.heartbeat = msg
            self._last_vehicle_heartbeat = time.monotonic()
            if first:
                self.send_heartbeat()  # a udpin link can only now reach the vehicle
        elif msg.get_srcComponent() != self.target_component:
            return
        self.last[mtype] = msg
        time_boot_ms = getattr(msg, "time_boot_ms", None)
        if isinstance(time_boot_ms, int) and mtype in (
            "GLOBAL_POSITION_INT",
            "SYSTEM_TIME",
            "ATTITUDE",
            "LOCAL_POSITION_NED",
        ):
            self.clock.update(time_boot_ms)

    def recv(
        self,
        types: Iterable[str] | str | None = None,
        timeout: float = 0.0,
        condition: Callable[[Message], bool] | None = None,
        *,
        through_stalls: bool = False,
    ) -> Message | None:
        """Next vehicle message of ``types`` satisfying ``condition``, or None.

        Waits at most ``timeout`` wall seconds; other messages are consumed
        (hooks still see them). With ``through_stalls`` (a retry's wait, meant in vehicle
        time), the wait also lasts until the vehicle's clock has run half the vehicle time it
        was meant to cover at the speedup seen when it began: a vehicle slowed or stalled by a
        loaded machine does not use up the retries while hardly any of its time passes. That
        extension ends after the link timeout at most (and tick() raises LinkLostError for a
        vehicle that sends no HEARTBEAT that long).
        """
        if isinstance(types, str):
            types = (types,)
        wanted = frozenset(types) if types is not None else None
        began = time.monotonic()
        end = began + max(0.0, timeout)
        v0 = self.clock.last_sample_s if through_stalls else None
        vehicle_due = 0.5 * max(0.0, timeout) * self.clock.speedup()
        while True:
            self.tick()
            consumed, msg = self._read_one()
            if msg is not None and (wanted is None or msg.get_type() in wanted):
                if condition is None or condition(msg):
                    return msg
            now = time.monotonic()
            remaining = end - now
            if remaining <= 0:
                v1 = self.clock.last_sample_s
                behind = v0 is not None and v1 is not None and v1 - v0 < vehicle_due
                if not behind or now - began > max(timeout, self.link_timeout):
                    return None
                remaining = 0.05
            if not consumed:
                self.master.select(min(remaining, 0.05))

    def drain(self, limit: int = 1000) -> None:
        """Process up to ``limit`` messages already queued, without waiting."""
        self.tick()
        for _ in range(limit):
            consumed, _ = self._read_one()
            if not consumed:
                return

    def wait_vehicle(self, timeout: float = 30.0) -> Message:
        """Wait for the target's HEARTBEAT (autopilot ARDUPILOTMEGA) and return it."""
        if self.heartbeat is not None:
            return self.heartbeat
        try:
            hb = self.recv("HEARTBEAT", timeout=timeout, condition=self.is_vehicle_heartbeat)
        except OverallTimeoutError:
            hb = None
        if hb is None:
            raise NoVehicleError(
                f"no HEARTBEAT from an ArduPilot vehicle (sysid {self.target_system}, "
                f"compid {self.target_component}) on {self.url} within {timeout:g} s"
            )
        return hb

    # -- commands ----------------------------------------------------------------

    def command_long(
        self,
        command: int,
        params: Iterable[float] = (),
        *,
        ack_timeout: float = 0.4,
        attempts: int = COMMAND_ATTEMPTS,
    ) -> int | None:
        """Send COMMAND_LONG and return the final MAV_RESULT, or None if never acked.

        Resends (confirmation incremented) when no COMMAND_ACK arrives, waiting
        ``ack_timeout`` s first and 1.5 times longer per retry (at most 2 s or
        ``ack_timeout``), in vehicle time (:meth:`backoff`); an IN_PROGRESS ack extends the wait.
        Acks queued before the send
        are drained first, so a stale ack of an earlier command is not taken for this one.
        """
        values = [float(p) for p in params]
        if len(values) > 7:
            raise ValueError(f"COMMAND_LONG takes 7 params, got {len(values)}")
        values += [0.0] * (7 - len(values))

        def is_ack(m: Message) -> bool:
            return m.command == command and self.addressed_to_us(m)

        self.drain()
        backoff = self.backoff(ack_timeout, max(2.0, ack_timeout), max(1, attempts))
        for confirmation in range(max(1, attempts)):
            self.mav.command_long_send(
                self.target_system, self.target_component, command, min(confirmation, 255), *values
            )
            wait = backoff.next()
            while True:
                ack = self.recv("COMMAND_ACK", timeout=wait, condition=is_ack, through_stalls=True)
                if ack is None:
                    break
                if ack.result == mavlink.MAV_RESULT_IN_PROGRESS:
                    wait = max(ack_timeout, 5.0)
                    continue
                return ack.result
        return None

    def command(self, command: int, params: Iterable[float] = (), *, what: str = "", **kw) -> None:
        """COMMAND_LONG that must be ACCEPTED; raises CommandRefusedError/CommandNoAckError."""
        label = what or command_name(command)
        result = self.command_long(command, params, **kw)
        if result is None:
            raise CommandNoAckError(f"{label}: no COMMAND_ACK from the vehicle")
        if result != mavlink.MAV_RESULT_ACCEPTED:
            raise CommandRefusedError(command, result, f"{label} refused: {enum_name('MAV_RESULT', result)}")

    def set_mode_command(self, custom_mode: int, **kw) -> int | None:
        """MAV_CMD_DO_SET_MODE with a copter custom mode; returns the MAV_RESULT."""
        return self.command_long(
            mavlink.MAV_CMD_DO_SET_MODE,
            (mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, custom_mode),
            **kw,
        )

    def set_message_interval(self, message_id: int, rate_hz: float) -> bool:
        """MAV_CMD_SET_MESSAGE_INTERVAL; True if the vehicle accepted it."""
        interval_us = int(round(1e6 / rate_hz)) if rate_hz > 0 else -1
        result = self.command_long(
            mavlink.MAV_CMD_SET_MESSAGE_INTERVAL,
            (message_id, interval_us),
            attempts=4,
        )
        return result == mavlink.MAV_RESULT_ACCEPTED

    def request_streams(self, all_rate_hz: int = 4, intervals: dict[int, float] | None = None) -> dict[int, bool]:
        """REQUEST_DATA_STREAM(ALL) plus per-message intervals {msgid: Hz}.

        Defaults to GLOBAL_POSITION_INT at 10 Hz and EXTENDED_SYS_STATE at 2 Hz;
        returns {msgid: accepted}.
        """
        self.mav.request_data_stream_send(
            self.target_system,
            self.target_component,
            mavlink.MAV_DATA_STREAM_ALL,
            all_rate_hz,
            1,
        )
        if intervals is None:
            intervals = {
                mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 10.0,
                mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 2.0,
            }
        return {msgid: self.set_message_interval(msgid, hz) for msgid, hz in intervals.items()}


def open_link(url: str = DEFAULT_URL, *, wait_timeout: float = 30.0, **link_options) -> VehicleLink:
    """Open ``url`` (VehicleLink's keyword options: ids, link_timeout) and wait for the vehicle's
    HEARTBEAT; closes the link on failure."""
    link = VehicleLink(url, **link_options)
    try:
        link.wait_vehicle(wait_timeout)
    except BaseException:
        link.close()
        raise
    return link
