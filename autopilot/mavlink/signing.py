"""MAVLink 2 signing policy, as ArduPilot applies it (pymavlink does the framing and the
SHA-256; this module decides what is accepted, signs what goes out and keeps the state).

- The key comes from `--signing-key FILE` (exactly 32 bytes: the key itself; anything else:
  a passphrase, hashed with SHA-256 as MAVProxy's `signing setup PASSPHRASE` does) or from a
  SETUP_SIGNING message. SETUP_SIGNING is refused while armed; an all-zero key clears it.
- With a key, every outgoing frame is signed, and an incoming frame is dropped unless its
  signature is right and its timestamp is newer than the last one of its stream (link id,
  system id, component id). A stream never seen before may start at most one minute behind
  the vehicle's own timestamp (the MAVLink rule, as in ArduPilot). Unsigned frames are taken
  only for UNSIGNED_ALLOWED and from an endpoint named trusted (none by default: an emulator
  has no USB port to trust).
- The key, the timestamp and every stream's last timestamp are stored in a small file beside
  the `--param-save` file, every STORE_EVERY_US of simulated time and at exit, so a restart
  cannot be replayed into (frames older than the stored stream timestamps are refused).
- Refused frames are counted (NAMED_VALUE_INT "SIG_BAD", 1 Hz while it changes) and reported
  by a STATUSTEXT at most every REPORT_EVERY_US.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from autopilot.mavlink.services import Service
from formats.signing_key import KEY_LEN, SigningKeyError, key_from_passphrase, load_key_file  # noqa: F401 (re-exported)

m = mavlink2
# What a GCS (or its radio) may send unsigned when a key is set: the radio's own link
# statistics, which a SiK radio injects without a key (ArduPilot accepts the same two).
# Nothing else: a HEARTBEAT would keep the GCS failsafe quiet, so it must be signed too.
UNSIGNED_ALLOWED = frozenset({m.MAVLINK_MSG_ID_RADIO_STATUS, m.MAVLINK_MSG_ID_RADIO})
SIGNING_EPOCH_UNIX_S = 1420070400  # 2015-01-01T00:00Z, MAVLink's signing epoch
SIM_EPOCH_UNIX_S = 1767225600  # 2026-01-01T00:00Z, simulated time 0 (as the tlogs)
NEW_STREAM_WINDOW = 6_000_000  # one minute in 10 us units
STORE_EVERY_US = 2_000_000
REPORT_EVERY_US = 10_000_000


class SigningError(SigningKeyError):
    """A key file or signing store that cannot be used; the message says why."""


SIM_EPOCH_TIMESTAMP = (SIM_EPOCH_UNIX_S - SIGNING_EPOCH_UNIX_S) * 100_000


def sim_timestamp(now_us: int) -> int:
    """The signing timestamp (10 us units since 2015) of a simulated time."""
    return SIM_EPOCH_TIMESTAMP + now_us // 10


class SigningPolicy:
    """Signing state of one vehicle, shared by all its links."""

    def __init__(self, key: bytes | None = None, store_path: str | None = None) -> None:
        self.key: bytes | None = None
        self.store_path = store_path
        self.timestamp = 0
        self.streams: dict[tuple[int, int, int], int] = {}
        self.refused = 0  # frames dropped: bad signature, replay, or unsigned
        self.refused_replay = 0  # of which good signatures with an old timestamp
        self._states: list = []
        self._dirty = False
        self._last_store_us = 0
        if store_path:
            self._load()
        if key is not None:
            self.set_key(key, save=False)

    # -- key and persistence -------------------------------------------------------------------
    @property
    def active(self) -> bool:
        return self.key is not None

    def set_key(self, key: bytes | None, timestamp: int = 0, save: bool = True) -> None:
        """Set (or with None / all zeros, clear) the key; the timestamp never goes back."""
        if key is not None and (len(key) != KEY_LEN or not any(key)):
            key = None
        self.key = key
        self.timestamp = max(self.timestamp, int(timestamp))
        for st in self._states:
            self._configure(st)
        if save:
            self.save()

    def _load(self) -> None:
        try:
            with open(self.store_path, encoding="utf-8") as fh:
                data = json.load(fh)
            key = bytes.fromhex(data["key"]) if data.get("key") else None
            self.timestamp = int(data.get("timestamp", 0))
            self.streams = {(int(a), int(b), int(c)): int(t) for a, b, c, t in data.get("streams", [])}
        except FileNotFoundError:
            return
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise SigningError(
                f"signing store {self.store_path}: unreadable ({exc}); delete it to start without a key"
            ) from None
        self.key = key if key and len(key) == KEY_LEN else None

    def save(self) -> None:
        """Write key, timestamp and stream timestamps atomically (temp file, fsync, rename)."""
        if not self.store_path or (self.key is None and not os.path.exists(self.store_path)):
            return  # never signed: nothing to keep
        data = {
            "key": self.key.hex() if self.key else None,
            "timestamp": self.current_timestamp(),
            "streams": [[*k, t] for k, t in sorted(self.streams.items())],
        }
        folder = os.path.dirname(os.path.abspath(self.store_path))
        fd, tmp = tempfile.mkstemp(prefix=".signing-", suffix=".tmp", dir=folder)
        try:
            os.fchmod(fd, 0o600)  # it holds a secret
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                json.dump(data, fh)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.store_path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        self._dirty = False

    def current_timestamp(self) -> int:
        return max([self.timestamp] + [st.timestamp for st in self._states])

    # -- wiring into the router ------------------------------------------------------------------
    def attach(self, link) -> None:
        """Give a link's encoder its signing state (one per link: its own link id)."""
        st = mavlink2.MAVLinkSigning()
        st.link_id = link.index & 0xFF
        st.stream_timestamps = self.streams  # one table for every link, as ArduPilot
        st.allow_unsigned_callback = lambda mav, msg_id, _link=link: self._allow_unsigned(_link, msg_id)
        self._states.append(st)
        self._configure(st)
        link.mav.signing = st

    def prepare_parser(self, link, parser) -> None:
        """A parser of `link` shares the link's state and checks with this policy's rules."""
        parser.signing = link.mav.signing
        parser.check_signature = lambda buf, sysid, compid, _p=parser: self._check(_p, buf, sysid, compid)

    def _configure(self, st) -> None:
        st.secret_key = self.key
        st.sign_outgoing = self.key is not None
        st.timestamp = max(st.timestamp, self.timestamp)

    def _allow_unsigned(self, link, msg_id: int) -> bool:
        if msg_id in UNSIGNED_ALLOWED or getattr(link, "trusted", False):
            return True
        self.refused += 1
        return False

    def _check(self, parser, msgbuf: bytearray, sysid: int, compid: int) -> bool:
        """The signature first, then the timestamp (so a forged frame cannot move a stream's
        timestamp ahead and lock its owner out)."""
        st = parser.signing
        h = hashlib.sha256()
        h.update(st.secret_key)
        h.update(msgbuf[:-6])
        if h.digest()[:6] != bytes(msgbuf[-6:]):
            return False  # counted by _allow_unsigned, which pymavlink asks next
        link_id = msgbuf[-13]
        ts = int.from_bytes(bytes(msgbuf[-12:-6]), "little")
        key = (link_id, sysid, compid)
        last = self.streams.get(key)
        if (last is not None and ts <= last) or (last is None and ts + NEW_STREAM_WINDOW < self.current_timestamp()):
            self.refused_replay += 1
            return False
        self.streams[key] = ts
        st.timestamp = max(st.timestamp, ts)
        self.timestamp = max(self.timestamp, ts)
        self._dirty = True
        return True

    # -- time --------------------------------------------------------------------------------------
    def tick(self, now_us: int) -> None:
        """Keep the outgoing timestamp at least the simulated clock's; store it now and then."""
        floor = sim_timestamp(now_us)
        for st in self._states:
            if st.timestamp < floor:
                st.timestamp = floor
        if self.timestamp < floor:
            self.timestamp = floor
            self._dirty = True
        if self.key is not None and self._dirty and now_us - self._last_store_us >= STORE_EVERY_US:
            self._last_store_us = now_us
            try:
                self.save()
            except OSError:
                pass  # a full disk must not stop the flight; retried later


class SigningService(Service):
    """SETUP_SIGNING, the SIG_BAD counter and the refusal STATUSTEXT."""

    def __init__(self, server, vehicle, policy: SigningPolicy) -> None:
        super().__init__(server, vehicle)
        self.policy = policy
        self._reported = 0
        self._last_report_us = -REPORT_EVERY_US
        self._last_value_us = -1_000_000
        self._sent_value = 0

    def handlers(self) -> dict:
        return {"SETUP_SIGNING": self._on_setup}

    def _on_setup(self, link, msg) -> None:
        if self.vehicle.armed:
            self.statustext(m.MAV_SEVERITY_WARNING, "Signing: setup refused while armed", link)
            return
        key = bytes(msg.secret_key)
        if not any(key):
            self.policy.set_key(None)
            self.statustext(m.MAV_SEVERITY_INFO, "Signing disabled", link)
            return
        try:
            self.policy.set_key(key, msg.initial_timestamp & 0xFFFFFFFFFFFF)
        except OSError as exc:
            self.statustext(m.MAV_SEVERITY_ERROR, f"Signing: key set, not stored: {exc.strerror}", link)
            return
        self.statustext(m.MAV_SEVERITY_INFO, "Signing key set", link)

    def tick(self, now_us: int) -> None:
        p = self.policy
        p.tick(now_us)
        total = p.refused
        if total != self._sent_value and now_us - self._last_value_us >= 1_000_000:
            self._last_value_us, self._sent_value = now_us, total
            self.server.broadcast(m.MAVLink_named_value_int_message(now_us // 1000 & 0xFFFFFFFF, b"SIG_BAD", total))
        if total > self._reported and now_us - self._last_report_us >= REPORT_EVERY_US:
            self.statustext(m.MAV_SEVERITY_WARNING, f"Signing: {total - self._reported} frames refused")
            self._reported, self._last_report_us = total, now_us
