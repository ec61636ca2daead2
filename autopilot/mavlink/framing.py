"""Unsigned MAVLink 2 frames packed in one pass, byte for byte as pymavlink's `MAVLink.send`
packs them, at a fraction of its cost (no header object, no CRC object, one struct call for
the payload).

A frame is the magic byte 0xFD, a 9-byte header (payload length, incompat flags 0, compat
flags 0, sequence, system, component, 24-bit message id), the payload with its trailing zero
bytes cut off (MAVLink 2 truncation; an all-zero payload keeps its first byte) and the
CRC-16/MCRF4XX of everything after the magic byte followed by the message's CRC_EXTRA byte.
The payload is packed with the message class's own `struct.Struct` (pymavlink's `unpacker`,
the same one its `pack` uses) from the fields in wire order, numeric arrays spread out
element by element and char fields as the bytes given, as pymavlink does. Signed frames and
MAVLink 1 are left to pymavlink (server.Link.send); tests/unit/test_framing.py checks every
message class of the dialect against pymavlink's bytes."""

from __future__ import annotations

import re
import struct
from collections import namedtuple
from operator import attrgetter

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

MAGIC_V2 = b"\xfd"
_HEADER = struct.Struct("<BBBBBBHB")  # the header after the magic byte
_CRC = struct.Struct("<H")
_TOKEN = re.compile(r"(\d*)([xcbB?hHiIlLqQnNefdspP])")
_mcrf4xx = getattr(mavlink2, "mcrf4xx", None)  # fastcrc's, as pymavlink uses when installed


def _crc_python(data: bytes, crc: int) -> int:
    """pymavlink's pure-Python CRC, where fastcrc is not installed."""
    acc = mavlink2.x25crc()
    acc.crc = crc
    acc.accumulate(data)
    return acc.crc


_crc16 = _mcrf4xx if _mcrf4xx is not None else _crc_python


class _Layout:
    """How one message class is packed: its payload Struct, the field getter, the arrays to
    spread out, the id bytes and the CRC_EXTRA byte."""

    __slots__ = ("pack", "get", "spread", "id_lo", "id_hi", "extra")

    def __init__(self, cls, sample) -> None:
        # a char field pymavlink keeps decoded also keeps the bytes given (`_NAME_raw`), and
        # packs those; which fields do is seen on an instance of the class (a light message
        # holds the bytes given in the field itself)
        cls = getattr(cls, "pymavlink_class", cls)
        names = [f"_{n}_raw" if hasattr(sample, f"_{n}_raw") else n for n in cls.ordered_fieldnames]
        tokens = _TOKEN.findall(cls.unpacker.format.lstrip("<>=!@"))
        if len(tokens) != len(names):
            raise ValueError(f"{cls.msgname}: {len(tokens)} struct fields for {len(names)} message fields")
        # (position, length) of every numeric array among the fields; char arrays are one `s`
        spread = [
            (i, n)
            for i, ((_count, code), n) in enumerate(zip(tokens, cls.array_lengths, strict=True))
            if n and code != "s"
        ]
        self.pack = cls.unpacker.pack
        getter = attrgetter(*names)
        self.get = getter if len(names) > 1 else (lambda msg: (getter(msg),))
        self.spread = tuple(reversed(spread))  # spread from the back so positions hold
        self.id_lo, self.id_hi = cls.id & 0xFFFF, cls.id >> 16
        self.extra = bytes([cls.crc_extra])

    def payload(self, msg) -> bytes:
        values = self.get(msg)
        if self.spread:
            values = list(values)
            for i, n in self.spread:
                seq = values[i]
                values[i : i + 1] = [seq[k] for k in range(n)]
        return self.pack(*values)


_LAYOUTS: dict[type, _Layout] = {}


def layout(msg) -> _Layout:
    """The packing of `msg`'s class, made on the first message of the class."""
    cls = type(msg)
    lay = _LAYOUTS.get(cls)
    if lay is None:
        lay = _LAYOUTS[cls] = _Layout(cls, msg)
    return lay


def frame_v2(msg, seq: int, sysid: int, compid: int) -> bytes:
    """The unsigned MAVLink 2 frame of `msg` with sequence number `seq`."""
    lay = _LAYOUTS.get(type(msg)) or layout(msg)
    payload = lay.payload(msg) if lay.spread else lay.pack(*lay.get(msg))
    if payload[-1] == 0:
        payload = payload.rstrip(b"\x00") or payload[:1]
    body = _HEADER.pack(len(payload), 0, 0, seq, sysid, compid, lay.id_lo, lay.id_hi) + payload
    return MAGIC_V2 + body + _CRC.pack(_crc16(body + lay.extra, 0xFFFF))


def light(cls):
    """A light stand-in for the pymavlink message class `cls`, for messages made only to be
    sent: a named tuple of its fields, built with the same arguments (and defaults) as
    `cls`, framed by frame_v2 to the same bytes, at a third of the cost of `cls`'s
    constructor (no header, buffer or bookkeeping objects). `get_type()` as pymavlink's;
    `to_pymavlink()` gives the real message (server.Link.send uses it to sign)."""
    # the constructor's parameters are the fields in `fieldnames` order (test_framing checks)
    base = namedtuple(cls.msgname, cls.fieldnames, defaults=cls.__init__.__defaults__)
    name = cls.msgname

    def get_type(self) -> str:
        return name

    def to_pymavlink(self):
        return cls(*self)

    return type(
        f"{name}_light",
        (base,),
        {"__slots__": (), "pymavlink_class": cls, "get_type": get_type, "to_pymavlink": to_pymavlink},
    )
