"""`--signing-key FILE` for the ground tools: the same file rules as the vehicle's
(formats.signing_key). pymavlink signs and checks; this only reads the key."""

from __future__ import annotations

from formats.signing_key import KEY_LEN, SigningKeyError, load_key_file

__all__ = ["KEY_LEN", "SigningKeyError", "load_key_file"]
