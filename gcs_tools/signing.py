"""`--signing-key FILE` for the ground tools: the same file rules as the vehicle's (exactly
32 bytes is the key; otherwise one line of text, a passphrase hashed with SHA-256 as
MAVProxy's `signing setup` does). pymavlink signs and checks; this only reads the key."""
from __future__ import annotations

import hashlib

KEY_LEN = 32


def load_key_file(path: str) -> bytes:
    """The 32-byte key in `path`; ValueError (exit 2) when it holds neither form."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(4097)
    except OSError as exc:
        raise ValueError(f"--signing-key {path}: {exc.strerror or exc}") from None
    if len(data) == KEY_LEN:
        return data
    try:
        text = data.decode("utf-8").strip()
    except UnicodeDecodeError:
        text = ""
    if not text or len(data) > 4096 or "\n" in text:
        raise ValueError(f"--signing-key {path}: want exactly 32 bytes (a key) or one line of text (a passphrase)")
    return hashlib.sha256(text.encode("utf-8")).digest()
