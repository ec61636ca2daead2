"""CAN buses for the mirror, opened from a text spec.

============================  ============================================================
spec                          bus
============================  ============================================================
``virtual:NAME``              python-can virtual channel NAME (this process only), sent
                              timestamps preserved (simulated time), own frames not echoed
``socketcan:IFACE``           Linux SocketCAN interface IFACE (e.g. a vcan), checked first
``slcan:DEVICE``              python-can SLCAN client on a serial device or pty
``slcan-pty:`` / ``slcan-pty:LINK``
                              this process is an SLCAN adapter on a new pseudo-terminal;
                              another process opens its slave device (``bus.device_path``,
                              or the symlink LINK) with any SLCAN client: python-can's
                              ``slcan`` interface, ``dronecan.make_driver("slcan:PATH")``,
                              ``python -m gcs_tools can-monitor --bus slcan:PATH``
============================  ============================================================

The pty route needs neither the vcan kernel module nor multicast.
"""

from __future__ import annotations

import errno
import logging
import os
import queue
import select
import threading
import time
import tty

import can

logger = logging.getLogger(__name__)

DEFAULT_BITRATE = 1_000_000
ALLOWED_SPECS = "virtual:NAME, socketcan:IFACE, slcan:DEVICE, slcan-pty: or slcan-pty:LINK"


class CanBusError(Exception):
    """A CAN bus spec cannot be opened; the message names the spec and the reason."""


class UnknownBusSpecError(CanBusError, ValueError):
    """The spec is not of a known form."""


class BusUnavailableError(CanBusError):
    """The spec is well formed but its interface or device cannot be opened here."""


def open_bus(spec: str, *, bitrate: int = DEFAULT_BITRATE) -> can.BusABC:
    """Open the CAN bus ``spec`` names (see the module docstring); raises CanBusError."""
    kind, sep, arg = spec.partition(":")
    if not sep:
        raise UnknownBusSpecError(f"unknown CAN bus spec {spec!r}: use {ALLOWED_SPECS}")
    if kind == "virtual":
        if not arg:
            raise UnknownBusSpecError(f"CAN bus spec {spec!r} needs a channel name: virtual:NAME")
        return can.Bus(interface="virtual", channel=arg, preserve_timestamps=True, receive_own_messages=False)
    if kind == "socketcan":
        return _open_socketcan(spec, arg)
    if kind == "slcan":
        return _open_slcan(spec, arg, bitrate)
    if kind == "slcan-pty":
        bus = PtySlcanBus(link=arg or None)
        logger.info("SLCAN adapter on %s%s", bus.device_path, f" (link {arg})" if arg else "")
        return bus
    raise UnknownBusSpecError(f"unknown CAN bus spec {spec!r}: use {ALLOWED_SPECS}")


def _open_socketcan(spec: str, iface: str) -> can.BusABC:
    if not iface:
        raise UnknownBusSpecError(f"CAN bus spec {spec!r} needs an interface: socketcan:IFACE")
    if "/" in iface or not os.path.exists(os.path.join("/sys/class/net", iface)):
        raise BusUnavailableError(
            f"CAN bus {spec!r}: no network interface {iface!r} on this machine (for a virtual "
            f"one: modprobe vcan; ip link add dev {iface} type vcan; ip link set up {iface})"
        )
    try:
        return can.Bus(interface="socketcan", channel=iface)
    except (can.CanError, OSError) as exc:
        raise BusUnavailableError(f"CAN bus {spec!r}: cannot open SocketCAN interface {iface!r}: {exc}") from exc


def _open_slcan(spec: str, device: str, bitrate: int) -> can.BusABC:
    if not device:
        raise UnknownBusSpecError(f"CAN bus spec {spec!r} needs a device: slcan:DEVICE")
    if not os.path.exists(device):
        raise BusUnavailableError(f"CAN bus {spec!r}: no device {device!r}")
    try:
        # A pty or USB adapter needs no settle time; python-can's default waits 2 s.
        return can.Bus(interface="slcan", channel=device, bitrate=bitrate, sleep_after_open=0)
    except can.CanInterfaceNotImplementedError as exc:
        raise BusUnavailableError(
            f"CAN bus {spec!r}: python-can's slcan interface needs pyserial (pip install pyserial): {exc}"
        ) from exc
    except (can.CanError, OSError, ValueError) as exc:
        raise BusUnavailableError(f"CAN bus {spec!r}: cannot open SLCAN device {device!r}: {exc}") from exc


# -- SLCAN adapter on a pseudo-terminal ------------------------------------------------------------

_ACK = b"\r"
_NACK = b"\a"
_SETUP_COMMANDS = frozenset("SsMmWXZUQ")  # bit rate, filters, timestamps...: accepted, no effect


def slcan_line(msg: can.Message) -> bytes:
    """The SLCAN (Lawicel) text line of a classic CAN frame, e.g. ``T0004060A8...\\r``."""
    if msg.is_extended_id:
        head = f"{'R' if msg.is_remote_frame else 'T'}{msg.arbitration_id:08X}{msg.dlc:d}"
    else:
        head = f"{'r' if msg.is_remote_frame else 't'}{msg.arbitration_id:03X}{msg.dlc:d}"
    body = "" if msg.is_remote_frame else bytes(msg.data).hex().upper()
    return (head + body).encode("ascii") + _ACK


def parse_slcan_frame(line: str) -> can.Message:
    """A can.Message from an SLCAN frame line (without its CR); raises ValueError."""
    kind = line[:1]
    id_len = {"t": 3, "r": 3, "T": 8, "R": 8}.get(kind)
    if id_len is None:
        raise ValueError(f"not an SLCAN frame line: {line!r}")
    can_id = int(line[1 : 1 + id_len], 16)
    dlc = int(line[1 + id_len : 2 + id_len], 10)
    if dlc > 8:
        raise ValueError(f"SLCAN DLC {dlc} > 8 in {line!r}")
    remote = kind in "rR"
    data = b"" if remote else bytes.fromhex(line[2 + id_len : 2 + id_len + 2 * dlc])
    if not remote and len(data) != dlc:
        raise ValueError(f"SLCAN line {line!r} has fewer data bytes than its DLC {dlc}")
    return can.Message(
        arbitration_id=can_id,
        is_extended_id=id_len == 8,
        is_remote_frame=remote,
        dlc=dlc,
        data=data,
        timestamp=time.time(),
    )


class PtySlcanBus(can.BusABC):
    """This process as an SLCAN adapter on the master side of a new pseudo-terminal.

    A client process opens ``device_path`` (the slave) and talks SLCAN to it: ``O``/``L``
    open the channel, ``C`` closes it, ``S``/``s`` etc. are acknowledged; ``V``, ``N``, ``F``
    are answered. Frames sent on this bus are written to the client as ``T`` lines while the
    channel is open and dropped while it is closed (counted in ``dropped_closed``). Frames
    the client transmits (``t``/``T`` lines) are received by :meth:`recv`.

    A background thread answers the client's commands at once, so clients that wait for
    acknowledgements (dronecan's SLCAN driver) work whatever the owner's poll rate. When the
    client stops reading and the pty fills up, send drops the frame and raises
    can.CanOperationError (only whole lines reach the client).
    """

    RX_QUEUE_LIMIT = 10_000
    PENDING_LIMIT = 4096

    def __init__(self, link: str | None = None, **kwargs) -> None:
        self._master, self._slave = os.openpty()
        self.device_path = os.ttyname(self._slave)
        self.link = link
        try:
            tty.setraw(self._slave)  # no echo, no CR/LF translation before the client opens it
            os.set_blocking(self._master, False)
            if link:
                self._make_link(link)
        except BaseException:
            os.close(self._master)
            os.close(self._slave)
            raise
        self.channel_info = f"SLCAN adapter on {self.device_path}"
        self.is_open = False  # the client sent O (or L) and no C since
        self.dropped_closed = 0
        self.rx_overflow = 0
        self.client_commands = 0
        self._rx: queue.SimpleQueue[can.Message] = queue.SimpleQueue()
        self.frames_dropped_full = 0
        self._wlock = threading.Lock()
        self._pending = b""  # the unwritten tail of a partly written line
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name=f"slcan-pty {self.device_path}", daemon=True)
        self._thread.start()
        super().__init__(channel=self.device_path, **kwargs)

    def _make_link(self, link: str) -> None:
        if os.path.islink(link):
            os.unlink(link)
        elif os.path.exists(link):
            raise CanBusError(f"slcan-pty:{link}: {link!r} exists and is not a symlink; choose another path")
        os.symlink(self.device_path, link)

    # -- transmit (owner -> client) --------------------------------------------------------------
    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Write ``msg`` to the client as an SLCAN line (dropped while the channel is closed)."""
        if self._stop.is_set():
            raise can.CanOperationError(f"{self.channel_info} is shut down")
        if msg.is_fd or msg.is_error_frame:
            raise can.CanOperationError("the SLCAN pty carries classic CAN data and remote frames only")
        if not self.is_open:
            self.dropped_closed += 1
            return
        self._write(slcan_line(msg), frame=True)

    def _write(self, data: bytes, frame: bool) -> None:
        """Write whole lines only: the tail of a partly written line is finished first;
        a frame that finds the pty full is dropped (CanOperationError)."""
        with self._wlock:
            try:
                if self._pending:
                    self._pending = self._pending[self._try_write(self._pending) :]
                if self._pending:
                    n = 0
                else:
                    n = self._try_write(data)
            except OSError as exc:
                raise can.CanOperationError(f"{self.channel_info}: write failed: {exc}") from exc
            if n == 0 and frame:
                self.frames_dropped_full += 1
                raise can.CanOperationError(
                    f"{self.channel_info}: pty buffer full (the client is not reading); frame dropped"
                )
            if n < len(data) and len(self._pending) < self.PENDING_LIMIT:
                self._pending += data[n:]

    def _try_write(self, data: bytes) -> int:
        try:
            return os.write(self._master, data)
        except BlockingIOError:
            return 0

    # -- receive (client -> owner) ---------------------------------------------------------------
    def _recv_internal(self, timeout: float | None):
        try:
            msg = self._rx.get(block=timeout is None or timeout > 0, timeout=timeout if timeout else None)
        except queue.Empty:
            return None, False
        return msg, False

    def _serve(self) -> None:
        buf = b""
        while not self._stop.is_set():
            try:
                ready, _, _ = select.select([self._master], [], [], 0.05)
                if not ready:
                    continue
                chunk = os.read(self._master, 4096)
            except BlockingIOError:
                continue
            except OSError as exc:
                if exc.errno in (errno.EBADF, errno.EIO) or self._stop.is_set():
                    return
                logger.warning("%s: read failed: %s", self.channel_info, exc)
                time.sleep(0.05)
                continue
            except ValueError:  # fd closed under select by shutdown
                return
            buf += chunk
            *lines, buf = buf.split(_ACK)
            if len(buf) > 256:  # no CR in sight: not SLCAN
                buf = b""
            for raw in lines:
                self._command(raw.strip(b"\n\a").decode("ascii", errors="replace"))

    def _command(self, line: str) -> None:
        self.client_commands += 1
        reply = _ACK
        head = line[:1]
        if not line:
            pass  # empty line: resync, ACK
        elif head in "OL":
            self.is_open = True
        elif head == "C":
            self.is_open = False
        elif head in _SETUP_COMMANDS:
            pass
        elif head == "F":
            reply = b"F00" + _ACK
        elif head == "V":
            reply = b"V1013" + _ACK
        elif head == "v":
            reply = b"vSTS" + _ACK
        elif head == "N":
            reply = b"NPTY0" + _ACK
        elif head in "tTrR":
            reply = self._client_frame(line)
        else:
            reply = _NACK
        try:
            self._write(reply, frame=False)
        except can.CanOperationError as exc:
            logger.debug("%s: reply not written: %s", self.channel_info, exc)

    def _client_frame(self, line: str) -> bytes:
        if not self.is_open:
            return _NACK
        try:
            msg = parse_slcan_frame(line)
        except ValueError as exc:
            logger.debug("%s: %s", self.channel_info, exc)
            return _NACK
        if self._rx.qsize() >= self.RX_QUEUE_LIMIT:
            self.rx_overflow += 1  # the owner does not poll: drop the newest
        else:
            self._rx.put(msg)
        return (b"Z" if msg.is_extended_id else b"z") + _ACK

    def shutdown(self) -> None:
        """Stop the adapter thread, close the pty and remove the symlink."""
        if self._is_shutdown:
            return
        super().shutdown()
        self._stop.set()
        self._thread.join(timeout=1.0)
        for fd in (self._master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.link and os.path.islink(self.link) and os.readlink(self.link) == self.device_path:
            os.unlink(self.link)
