"""The MAVLink router: links (a transport plus pymavlink's generated codec each) and the
services that handle message types. The router holds no protocol logic of its own. Unsigned
frames are packed by framing.py (pymavlink's bytes, cheaper); signed ones by pymavlink."""

from __future__ import annotations

import logging
import os

os.environ.setdefault("MAVLINK20", "1")

from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.framing import frame_v2
from autopilot.mavlink.services import Service
from autopilot.mavlink.transport import Transport

log = logging.getLogger(__name__)
Handler = Callable[["Link", object], None]


class _Writer:
    """File-like object the pymavlink codec writes packed (signed) frames into."""

    def __init__(self, link: Link) -> None:
        self.link = link

    def write(self, data: bytes) -> None:
        self.link.write(bytes(data))


@dataclass
class LinkStats:
    received: int = 0
    bad: int = 0
    ignored: int = 0
    sent: int = 0


class Link:
    """One MAVLink channel. Parsing restarts at every datagram on packet transports, so a
    corrupt datagram cannot swallow the start of the next one (gcs-clients.md)."""

    def __init__(self, server: MavlinkServer, index: int, transport: Transport) -> None:
        self.server = server
        self.index = index
        self.transport = transport
        # the transport's advance(), None when it has none of its own (nothing to call per poll)
        self.advance = transport.advance if type(transport).advance is not Transport.advance else None
        self.mav = mavlink2.MAVLink(_Writer(self), srcSystem=server.sysid, srcComponent=server.compid)
        self._parsers: dict[object, mavlink2.MAVLink] = {}
        self.stats = LinkStats()
        self.state: dict[str, object] = {}  # per-link state owned by services
        self.trusted = False  # unsigned frames accepted here (signing.py)
        if server.signing is not None:
            server.signing.attach(self)

    def _parser(self, peer: object) -> mavlink2.MAVLink:
        p = self._parsers.get(peer)
        if p is None or not self.transport.stream:
            p = mavlink2.MAVLink(None, srcSystem=self.server.sysid, srcComponent=self.server.compid)
            p.robust_parsing = True
            if self.server.signing is not None:
                self.server.signing.prepare_parser(self, p)
            if self.transport.stream:
                self._parsers[peer] = p
        return p

    def receive(self, now_s: float) -> list:
        dgs = self.transport.recv(now_s)
        if not dgs:
            return dgs
        msgs = []
        sig = self.server.signing
        for dg in dgs:
            refused = sig.refused if sig is not None else 0
            try:
                parsed = self._parser(dg.peer).parse_buffer(dg.data) or []
            except Exception:  # pymavlink raises on some malformed frames even when robust
                self.stats.bad += 1
                continue
            unsigned = sig.refused - refused if sig is not None else 0  # dropped by the signing policy
            for m in parsed:
                if m.get_type() == "BAD_DATA":
                    if unsigned > 0:
                        unsigned -= 1
                        self.stats.ignored += 1
                        continue
                    self.stats.bad += 1
                else:
                    self.stats.received += 1
                    msgs.append(m)
                    for tap in self.server.taps:
                        tap("rx", self, bytes(m.get_msgbuf()))
        return msgs

    def send(self, msg) -> None:
        """Pack and send one message (pymavlink's or a framing.light one) with the link's next
        sequence number: signed by pymavlink when the link signs, else packed by frame_v2."""
        mav = self.mav
        if mav.signing.sign_outgoing:
            mav.send(msg.to_pymavlink() if hasattr(msg, "pymavlink_class") else msg)
        else:
            data = frame_v2(msg, mav.seq, mav.srcSystem, mav.srcComponent)
            self.transport.send(data)
            for tap in self.server.taps:
                tap("tx", self, data)
            mav.seq = (mav.seq + 1) & 0xFF  # after the write, as pymavlink's send
        self.stats.sent += 1

    def write(self, data: bytes) -> None:
        """Send a packed frame (pymavlink's signed ones come this way)."""
        self.transport.send(data)
        for tap in self.server.taps:
            tap("tx", self, data)


@dataclass
class MavlinkServer:
    sysid: int = 1
    compid: int = 1
    links: list[Link] = field(default_factory=list)
    taps: list[Callable[[str, Link, bytes], None]] = field(
        default_factory=list
    )  # sinks: every packet sent and every valid one received
    services: list = field(default_factory=list)
    handlers: dict[str, list[Handler]] = field(default_factory=dict)
    now_us: int = 0
    wall_s: float = 0.0
    handler_errors: int = 0
    current_msg: object = None  # the message being dispatched (who asked, for services)
    signing: object = None  # a signing.SigningPolicy: checks incoming, signs outgoing
    gate: Callable[[Link, object], bool] | None = None  # access.WriteGate: who may steer
    wall_clock: Callable[[], float] | None = None  # the wall time of a poll given none (Pacer.wall_s)
    _comm_last: tuple = (0, 0)
    _ticking: list | None = None  # services whose tick does something (None: to be listed)

    def add_link(self, transport: Transport) -> Link:
        link = Link(self, len(self.links), transport)
        self.links.append(link)
        for s in self.services:
            s.wake_us = 0  # a new link: every service looks at it
        return link

    def add_service(self, service) -> None:
        self.services.append(service)
        for name, fn in service.handlers().items():
            self.handlers.setdefault(name, []).append(fn)
        self._ticking = None

    def _services_that_tick(self) -> list:
        """The services with periodic work (a tick of their own), in the order added."""
        self._ticking = [s for s in self.services if type(s).tick is not Service.tick or "tick" in vars(s)]
        return self._ticking

    def addressed_to_us(self, msg) -> bool:
        ts = getattr(msg, "target_system", None)
        if ts not in (None, 0, self.sysid):
            return False
        tc = getattr(msg, "target_component", None)
        return tc in (None, 0, self.compid)

    def poll(self, now_us: int, wall_s: float | None = None) -> None:
        """Receive and dispatch what is waiting (each transport reads a bounded amount per
        poll), then let each service do its periodic work. `wall_s` defaults to `wall_clock()`
        (so that the poll is itself the scheduler task)."""
        if wall_s is None:
            wall_s = self.wall_clock()
        self.now_us, self.wall_s = now_us, wall_s
        for link in self.links:
            if link.advance is not None:
                link.advance(now_us)
            msgs = link.receive(wall_s)
            if msgs:
                self._dispatch(link, msgs)
        for s in self._ticking or self._services_that_tick():
            if now_us >= s.wake_us:
                s.tick(now_us)

    def _dispatch(self, link: Link, msgs: list) -> None:
        for msg in msgs:
            fns = self.handlers.get(msg.get_type())
            if not fns or not self.addressed_to_us(msg) or (self.gate is not None and not self.gate(link, msg)):
                link.stats.ignored += 1
                continue
            self.current_msg = msg
            for fn in fns:
                try:
                    fn(link, msg)
                except Exception as exc:  # a bug in one handler must not stop the flight
                    self.handler_errors += 1
                    log.exception("MAVLink handler for %s failed", msg.get_type())
                    text = f"Error handling {msg.get_type()}: {type(exc).__name__}"[:50]
                    link.send(mavlink2.MAVLink_statustext_message(mavlink2.MAV_SEVERITY_ERROR, text.encode()))

    def broadcast(self, msg) -> None:
        for link in self.links:
            link.send(msg)

    @property
    def bad_packets(self) -> int:
        return sum(link.stats.bad for link in self.links)

    @property
    def dropped_packets(self) -> int:
        """Lost before parsing: junk datagrams, kernel overflow, simulated loss on the way in."""
        return sum(link.transport.dropped for link in self.links)

    def comm_status(self) -> tuple[int, int]:
        """SYS_STATUS (drop_rate_comm in c%, errors_comm): the share of incoming packets lost
        since the last call, and the running count of bad and dropped packets (uint16)."""
        dropped, received = self.dropped_packets, sum(link.stats.received for link in self.links)
        d0, r0 = self._comm_last
        self._comm_last = (dropped, received)
        lost, total = dropped - d0, (dropped - d0) + (received - r0)
        rate = int(round(10000 * lost / total)) if total > 0 else 0
        return min(rate, 10000), (self.bad_packets + dropped) & 0xFFFF

    def close(self) -> None:
        for link in self.links:
            link.transport.close()
