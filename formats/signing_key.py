"""The `--signing-key FILE` format, read the same way by the vehicle and the ground tools:
a file of exactly 32 bytes is the key itself; any other file holds one line of UTF-8 text,
a passphrase hashed with SHA-256 as MAVProxy's `signing setup PASSPHRASE` does."""

from __future__ import annotations

import hashlib

KEY_LEN = 32
MAX_PASSPHRASE_BYTES = 4096


class SigningKeyError(ValueError):
    """A key file that cannot be used; the message says why and what is allowed (a bad
    command-line value, not a malformed recording: so no FormatError)."""


def key_from_passphrase(passphrase: str) -> bytes:
    """MAVProxy's `signing setup PASSPHRASE`: the key is SHA-256 of the passphrase."""
    return hashlib.sha256(passphrase.encode("utf-8")).digest()


def load_key_file(path: str) -> bytes:
    """The 32-byte key in `path`; SigningKeyError when it holds neither form."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_PASSPHRASE_BYTES + 1)
    except OSError as exc:
        raise SigningKeyError(f"--signing-key {path}: {exc.strerror or exc}") from None
    if len(data) == KEY_LEN:
        return data
    try:
        text = data.decode("utf-8").strip()
    except UnicodeDecodeError:
        raise SigningKeyError(f"--signing-key {path}: not a 32-byte key and not a UTF-8 passphrase") from None
    if not text or len(data) > MAX_PASSPHRASE_BYTES or "\n" in text:
        raise SigningKeyError(
            f"--signing-key {path}: want exactly 32 bytes (a key) or one line of text "
            "(a passphrase, hashed with SHA-256 as MAVProxy does)"
        )
    return key_from_passphrase(text)
