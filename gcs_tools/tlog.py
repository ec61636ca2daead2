"""Whole telemetry logs for the ground tools: a tlog loaded into memory and the vehicle it
came from. Reading and writing records is :mod:`formats.tlog` (shared with the vehicle's
recorder); its names are re-exported here for the ground tools."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from formats.tlog import (
    MAGIC_V1,
    MAGIC_V2,
    MAX_PACKET_BYTES,
    MAX_RECORD_BYTES,
    STAMP,
    STAMP_BYTES,
    PathLike,
    TlogError,
    TlogFormatError,
    TlogReader,
    TlogRecord,
    TlogWriter,
    iter_tlog,
    packet_length,
)

__all__ = [
    "MAGIC_V1",
    "MAGIC_V2",
    "MAX_PACKET_BYTES",
    "MAX_RECORD_BYTES",
    "STAMP",
    "STAMP_BYTES",
    "PathLike",
    "TlogError",
    "TlogFormatError",
    "TlogReader",
    "TlogRecord",
    "TlogWriter",
    "iter_tlog",
    "packet_length",
    "MAV_AUTOPILOT_INVALID",
    "MAV_TYPE_GCS",
    "MAV_MODE_FLAG_SAFETY_ARMED",
    "VehicleInfo",
    "Tlog",
    "is_vehicle_heartbeat",
    "find_vehicle",
    "load_tlog",
]

MAV_AUTOPILOT_INVALID = mavlink.MAV_AUTOPILOT_INVALID
MAV_TYPE_GCS = mavlink.MAV_TYPE_GCS
MAV_MODE_FLAG_SAFETY_ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED


# -- loaded logs ---------------------------------------------------------------------


@dataclass(frozen=True)
class VehicleInfo:
    """The vehicle of a log: the first HEARTBEAT whose autopilot is not INVALID (8)."""

    sysid: int
    compid: int
    type: int
    autopilot: int


@dataclass
class Tlog:
    """A whole tlog in memory with the reader's counters."""

    path: str
    records: list[TlogRecord]
    bad_bytes: int = 0
    bad_chunks: int = 0
    unknown: int = 0

    @property
    def start_us(self) -> int | None:
        return self.records[0].timestamp_us if self.records else None

    @property
    def end_us(self) -> int | None:
        return self.records[-1].timestamp_us if self.records else None

    @property
    def duration_s(self) -> float:
        if not self.records:
            return 0.0
        return (self.records[-1].timestamp_us - self.records[0].timestamp_us) * 1e-6

    def vehicle(self) -> VehicleInfo | None:
        """See :func:`find_vehicle`."""
        return find_vehicle(self.records)

    def from_system(self, sysid: int) -> list[TlogRecord]:
        """Records whose source system is ``sysid``."""
        return [r for r in self.records if r.msg.get_srcSystem() == sysid]


def is_vehicle_heartbeat(msg: Any) -> bool:
    """True for a HEARTBEAT from an autopilot (autopilot != INVALID, type != GCS)."""
    return msg.get_type() == "HEARTBEAT" and msg.autopilot != MAV_AUTOPILOT_INVALID and msg.type != MAV_TYPE_GCS


def find_vehicle(records) -> VehicleInfo | None:
    """The first system sending a vehicle HEARTBEAT (see is_vehicle_heartbeat), or None."""
    for record in records:
        msg = record.msg
        if is_vehicle_heartbeat(msg):
            return VehicleInfo(msg.get_srcSystem(), msg.get_srcComponent(), msg.type, msg.autopilot)
    return None


def load_tlog(path: PathLike, *, include_unknown: bool = False) -> Tlog:
    """Read a whole tlog; raises TlogFormatError if it holds no valid record."""
    reader = TlogReader(path, include_unknown=include_unknown)
    records = list(reader)
    if not records:
        if reader.bad_bytes:
            raise TlogFormatError(f"{os.fspath(path)}: not a tlog: no valid MAVLink record in {reader.bad_bytes} bytes")
        raise TlogFormatError(f"{os.fspath(path)}: empty tlog (no records)")
    return Tlog(reader.path, records, reader.bad_bytes, reader.bad_chunks, reader.unknown)
