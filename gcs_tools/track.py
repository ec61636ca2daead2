"""--track-csv: every GLOBAL_POSITION_INT as a CSV row, for measuring the flown path."""

from __future__ import annotations

import csv
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

from gcs_tools.connect import Message, VehicleLink

TRACK_CSV_COLUMNS = (
    "time_boot_ms",
    "lat_deg",
    "lon_deg",
    "relative_alt_m",
    "vx_mps",
    "vy_mps",
    "vz_mps",
    "mission_seq",
)


class TrackRecorder:
    """Link hook writing every GLOBAL_POSITION_INT as a CSV row (TRACK_CSV_COLUMNS).

    ``mission_seq`` is the last MISSION_CURRENT.seq seen, -1 before any.
    """

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.writer = csv.writer(stream, lineterminator="\n")
        self.writer.writerow(TRACK_CSV_COLUMNS)
        self.mission_seq = -1
        self.rows = 0

    def __call__(self, msg: Message) -> None:
        mtype = msg.get_type()
        if mtype == "MISSION_CURRENT":
            self.mission_seq = msg.seq
        elif mtype == "GLOBAL_POSITION_INT":
            self.writer.writerow(
                (
                    msg.time_boot_ms,
                    f"{msg.lat / 1e7:.7f}",
                    f"{msg.lon / 1e7:.7f}",
                    f"{msg.relative_alt / 1000.0:.3f}",
                    f"{msg.vx / 100.0:.2f}",
                    f"{msg.vy / 100.0:.2f}",
                    f"{msg.vz / 100.0:.2f}",
                    self.mission_seq,
                )
            )
            self.rows += 1


@contextmanager
def recording_track(link: VehicleLink, path: str | Path | None) -> Iterator[TrackRecorder | None]:
    """Record to ``path`` while the block runs (yields None and records nothing without a path)."""
    if path is None:
        yield None
        return
    # Line buffered: rows are on disk even if the process is killed.
    with open(path, "w", newline="", encoding="utf-8", buffering=1) as fh:
        recorder = TrackRecorder(fh)
        link.add_hook(recorder)
        try:
            yield recorder
        finally:
            link.remove_hook(recorder)


def load_track_csv(path: str | Path) -> list[dict[str, float]]:
    """Rows of a --track-csv file as dicts of floats (time_boot_ms and mission_seq as int)."""
    rows = []
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            parsed: dict[str, float] = {k: float(v) for k, v in row.items()}
            parsed["time_boot_ms"] = int(parsed["time_boot_ms"])
            parsed["mission_seq"] = int(parsed["mission_seq"])
            rows.append(parsed)
    return rows
