"""`--signing-key FILE` for the ground tools: the same file rules as the vehicle's
(formats.signing_key). pymavlink signs and checks; this reads the key, hands it to a
connection, and re-signs recorded packets for `replay`."""

from __future__ import annotations

from formats.signing_key import KEY_LEN, SigningKeyError, load_key_file

__all__ = ["KEY_LEN", "SigningKeyError", "Resigner", "load_key_file", "optional_key", "use_key"]


def optional_key(path: str | None) -> bytes | None:
    """The key in `path`, or None when no --signing-key was given."""
    return load_key_file(path) if path else None


def use_key(conn, key: bytes | None) -> None:
    """Sign every frame `conn` (a pymavlink mavfile) sends with `key` and accept only frames
    signed with it (pymavlink drops the rest as BAD_DATA). No key: nothing changes."""
    if key is not None:
        conn.setup_signing(key, sign_outgoing=True)


class Resigner:
    """Recorded packets packed again, signed with `conn`'s key at the time they are sent:
    the sender's sysid, compid and sequence number are kept; a MAVLink 1 packet goes out as
    signed MAVLink 2 (MAVLink 1 has no signature); a recorded signature is replaced (its
    timestamp is old, a GCS would take it for a replay)."""

    def __init__(self, conn) -> None:
        self.mav = conn.mav

    def packet(self, msg) -> bytes | None:
        """`msg` (a decoded pymavlink message) signed; None for a message id the dialect
        does not know (it cannot be packed again)."""
        if msg.get_type().startswith("UNKNOWN"):
            return None
        mav = self.mav
        mav.srcSystem, mav.srcComponent, mav.seq = msg.get_srcSystem(), msg.get_srcComponent(), msg.get_seq()
        return bytes(msg.pack(mav))
