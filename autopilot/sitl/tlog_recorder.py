"""--tlog: a sink that records every MAVLink packet the vehicle sends and every valid one it
receives, in pymavlink's tlog format, stamped with *simulated* time so that two identical runs
give identical files. Sim time 0 is mapped to TLOG_EPOCH_US (2026-01-01T00:00:00Z), so tools
that read the stamp as a date (MAVExplorer, mavlogdump) show a sensible one."""

from __future__ import annotations

TLOG_EPOCH_US = 1_767_225_600_000_000


class TlogRecorder:
    """A server tap writing each packet with the simulated time as its stamp."""

    def __init__(self, server, path: str) -> None:
        from formats.tlog import TlogWriter

        self.server = server
        self.writer = TlogWriter(path)
        server.taps.append(self)

    def __call__(self, direction: str, link, data: bytes) -> None:
        self.writer.write(TLOG_EPOCH_US + self.server.now_us, data)

    def close(self) -> None:
        self.writer.close()
