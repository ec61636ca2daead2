"""formats.tlog: TlogWriter / TlogReader round trips, flushing, bad data, the real
ArduPilot MAVLink 1 tlog in ../shared/data."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import threading

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402

from formats.tlog import TlogFormatError, TlogReader, TlogWriter, iter_tlog  # noqa: E402
from gcs_tools.tlog import load_tlog  # noqa: E402

M = mavlink2
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REAL_TLOG = os.path.join(ROOT, "..", "shared", "data", "arducopter-3.2-bench.tlog")
T0 = 1_700_000_000_000_000  # a wall-clock-like start, in microseconds

needs_real_tlog = pytest.mark.skipif(
    not os.path.exists(REAL_TLOG),
    reason=f"real ArduPilot tlog not found at {os.path.normpath(REAL_TLOG)} (CI keeps shared/ beside the clone)",
)


def packer(sysid=1, compid=1):
    return M.MAVLink(None, srcSystem=sysid, srcComponent=compid)


def sample_messages():
    """A few MAVLink messages of different shapes (with extensions, strings, arrays)."""
    return [
        M.MAVLink_heartbeat_message(
            M.MAV_TYPE_QUADROTOR,
            M.MAV_AUTOPILOT_ARDUPILOTMEGA,
            M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            4,
            M.MAV_STATE_STANDBY,
            3,
        ),
        M.MAVLink_attitude_message(1234, 0.1, -0.2, 3.0, 0.01, 0.02, 0.03),
        M.MAVLink_global_position_int_message(1300, -353632620, 1491652370, 584090, 10250, 120, -40, 5, 9000),
        M.MAVLink_statustext_message(M.MAV_SEVERITY_INFO, b"Hello tlog", 0, 0),
        M.MAVLink_vfr_hud_message(0.0, 1.5, 90, 50, 10.25, 0.5),
    ]


def write_sample(path, count=25, v1_every=3, step_us=100_000):
    """Write ``count`` packets (every ``v1_every``-th as MAVLink 1); returns what was written."""
    mav = packer()
    written = []
    with TlogWriter(path) as w:
        for i in range(count):
            msg = sample_messages()[i % 5]
            raw = msg.pack(mav, force_mavlink1=(i % v1_every == 0))
            ts = T0 + i * step_us
            w.write(ts, raw)
            written.append((ts, msg.get_type(), bytes(raw)))
    return written


def test_round_trip_mavlink1_and_2(tmp_path):
    path = tmp_path / "rt.tlog"
    written = write_sample(path)
    reader = TlogReader(path)
    records = list(reader)
    assert [(r.timestamp_us, r.msg.get_type(), r.raw) for r in records] == written
    assert {r.raw[0] for r in records} == {0xFE, 0xFD}  # both protocol versions present
    assert (reader.messages, reader.bad_bytes, reader.bad_chunks, reader.unknown) == (25, 0, 0, 0)
    gpi = next(r.msg for r in records if r.msg.get_type() == "GLOBAL_POSITION_INT")
    assert (gpi.lat, gpi.lon, gpi.relative_alt, gpi.hdg) == (-353632620, 1491652370, 10250, 9000)
    assert gpi.get_srcSystem() == 1 and gpi.get_srcComponent() == 1
    text = next(r.msg for r in records if r.msg.get_type() == "STATUSTEXT")
    assert text.text == "Hello tlog"
    assert records[3].msg._timestamp == pytest.approx((T0 + 300_000) * 1e-6)
    assert os.path.getsize(path) == sum(8 + len(raw) for _, _, raw in written)


def test_file_reads_with_pymavlink_mavlink_connection(tmp_path):
    path = str(tmp_path / "pm.tlog")
    written = write_sample(path)
    log = mavutil.mavlink_connection(path)
    seen = []
    while True:
        msg = log.recv_msg()
        if msg is None:
            break
        seen.append((round(msg._timestamp * 1e6), msg.get_type()))
    log.close()
    assert seen == [(ts, mtype) for ts, mtype, _ in written]


def test_writer_flushes_once_timestamps_pass_one_second(tmp_path):
    path = tmp_path / "flush.tlog"
    mav = packer()
    raw = sample_messages()[1].pack(mav)
    w = TlogWriter(path, flush_every_s=1.0)
    for i in range(10):  # t = 0.0 .. 0.9 s: still buffered
        w.write(T0 + i * 100_000, raw)
    assert list(iter_tlog(path)) == []
    w.write(T0 + 1_000_000, raw)  # 1 s after the first record: flushed
    assert [r.timestamp_us for r in iter_tlog(path)] == [T0 + i * 100_000 for i in range(11)]
    w.write(T0 + 1_500_000, raw)  # 0.5 s after that flush: buffered again
    assert len(list(iter_tlog(path))) == 11
    w.write(T0 + 2_000_000, raw)
    assert len(list(iter_tlog(path))) == 13
    w.write(T0 + 2_100_000, raw)
    w.close()  # close flushes (and fsyncs)
    assert len(list(iter_tlog(path))) == 14
    assert w.closed and w.records == 14
    w.close()  # a second close is harmless


def test_the_file_only_ever_holds_whole_records(tmp_path):
    """What the OS holds (all a kill -9 leaves) ends on a record boundary after every write.

    3000 records of mixed sizes over 3 s of timestamps: a buffered file would hand over
    8 KB chunks between the once-a-second flushes and cut a record at each."""
    path = tmp_path / "whole.tlog"
    mav = packer()
    raws = [bytes(m.pack(mav, force_mavlink1=(k == 2))) for k, m in enumerate(sample_messages())]
    w = TlogWriter(path, flush_every_s=1.0)
    boundaries = {0}
    end = 0
    sizes_seen = set()
    for i in range(3000):
        raw = raws[i % len(raws)]
        w.write(T0 + i * 1000, raw)
        end += 8 + len(raw)
        boundaries.add(end)
        size = os.path.getsize(path)
        assert size in boundaries, f"after record {i}: {size} bytes is inside a record"
        sizes_seen.add(size)
    assert len(sizes_seen) >= 3  # it did flush (at 1 s and 2 s), not only at close
    w.close()
    assert os.path.getsize(path) == end


def test_pending_records_are_written_once_the_buffer_limit_is_reached(tmp_path):
    path = tmp_path / "limit.tlog"
    raw = bytes(sample_messages()[1].pack(packer()))
    w = TlogWriter(path, flush_every_s=1.0)
    w.MAX_PENDING_BYTES = 10 * (8 + len(raw))
    for _ in range(25):
        w.write(T0, raw)  # the clock stands still: only the size limit flushes
    assert os.path.getsize(path) == 20 * (8 + len(raw))
    w.close()
    assert len(list(iter_tlog(path))) == 25


def test_a_short_write_is_completed_without_loss(tmp_path):
    """A file that takes at most 7 bytes a call (as on a full disk or a signal)."""
    path = tmp_path / "short.tlog"
    raw = bytes(sample_messages()[3].pack(packer()))
    w = TlogWriter(path, flush_every_s=0)
    real = w._file

    class Short:
        closed = property(lambda self: real.closed)

        def write(self, data):
            return real.write(bytes(data[:7]))

        def fileno(self):
            return real.fileno()

        def close(self):
            real.close()

    w._file = Short()
    for i in range(3):
        w.write(T0 + i, raw)
    w.close()
    assert [r.raw for r in iter_tlog(path)] == [raw] * 3


def test_flush_every_zero_flushes_each_record(tmp_path):
    path = tmp_path / "zero.tlog"
    raw = sample_messages()[0].pack(packer())
    w = TlogWriter(path, flush_every_s=0)
    w.write(5, raw)
    assert len(list(iter_tlog(path))) == 1
    w.close()


def test_bad_data_is_skipped_and_counted(tmp_path):
    good = tmp_path / "good.tlog"
    written = write_sample(good, count=10)
    data = good.read_bytes()
    offsets = [0]
    for _, _, raw in written:
        offsets.append(offsets[-1] + 8 + len(raw))
    garbage1 = b"\x00\x01garbage\xfe\x09"  # contains a v1 start byte that fails its CRC
    garbage2 = bytes(range(40))
    corrupted = (
        data[: offsets[3]] + garbage1 + data[offsets[3] : offsets[7]] + garbage2 + data[offsets[7] :] + b"\x00\x00\x00"
    )  # and a truncated tail
    bad = tmp_path / "bad.tlog"
    bad.write_bytes(corrupted)
    reader = TlogReader(bad)
    records = list(reader)
    assert [(r.timestamp_us, r.raw) for r in records] == [(ts, raw) for ts, _, raw in written]
    assert reader.bad_chunks == 3
    assert reader.bad_bytes == len(garbage1) + len(garbage2) + 3
    loaded = load_tlog(bad)
    assert (len(loaded.records), loaded.bad_bytes, loaded.bad_chunks) == (10, reader.bad_bytes, 3)


def test_corrupt_crc_drops_only_that_record(tmp_path):
    path = tmp_path / "crc.tlog"
    written = write_sample(path, count=6)
    data = bytearray(path.read_bytes())
    second = 8 + len(written[0][2])
    data[second + 8 + 7] ^= 0xFF  # a payload byte of record 2
    path.write_bytes(bytes(data))
    reader = TlogReader(path)
    got = [r.timestamp_us for r in reader]
    assert got == [ts for i, (ts, _, _) in enumerate(written) if i != 1]
    assert reader.bad_chunks == 1 and reader.bad_bytes == 8 + len(written[1][2])


def test_unknown_message_ids_are_counted_and_optionally_yielded(tmp_path):
    path = tmp_path / "unknown.tlog"
    hb = sample_messages()[0].pack(packer())
    payload = b"\x01\x02\x03"
    # A MAVLink 2 frame of message id 0xABCDE (not in the dialect), sysid 7 compid 9.
    unknown = bytes([0xFD, len(payload), 0, 0, 5, 7, 9, 0xDE, 0xBC, 0x0A]) + payload + b"\x00\x00"
    with TlogWriter(path) as w:
        w.write(T0, hb)
        w.write(T0 + 1, unknown)
        w.write(T0 + 2, hb)
    reader = TlogReader(path)
    assert [r.msg.get_type() for r in reader] == ["HEARTBEAT", "HEARTBEAT"]
    assert reader.unknown == 1 and reader.bad_bytes == 0
    records = list(TlogReader(path, include_unknown=True))
    assert records[1].raw == unknown
    assert (records[1].msg.get_srcSystem(), records[1].msg.get_srcComponent()) == (7, 9)


@pytest.mark.parametrize(
    "ts, raw, error, text",
    [
        (-1, None, ValueError, "0..2\\*\\*64-1"),
        (2**64, None, ValueError, "0..2\\*\\*64-1"),
        (1.5, None, TypeError, "must be an int"),
        (1, b"", TlogFormatError, "starts with nothing"),
        (1, b"\x55\x01\x02", TlogFormatError, "starts with 0x55"),
        (1, "text", TypeError, "bytes-like"),
    ],
)
def test_writer_rejects_bad_input(tmp_path, ts, raw, error, text):
    if raw is None:
        raw = sample_messages()[0].pack(packer())
    with TlogWriter(tmp_path / "x.tlog") as w, pytest.raises(error, match=text):
        w.write(ts, raw)


def test_writer_rejects_more_or_less_than_one_packet(tmp_path):
    raw = bytes(sample_messages()[0].pack(packer()))
    with TlogWriter(tmp_path / "x.tlog") as w:
        with pytest.raises(TlogFormatError, match="not one MAVLink packet"):
            w.write(1, raw + raw)
        with pytest.raises(TlogFormatError, match="not one MAVLink packet"):
            w.write(1, raw[:-1])
    with pytest.raises(ValueError, match="is closed"):
        w.write(1, raw)
    with pytest.raises(ValueError, match="flush_every_s"):
        TlogWriter(tmp_path / "y.tlog", flush_every_s=-1)


def test_writer_is_thread_safe(tmp_path):
    path = tmp_path / "threads.tlog"
    raws = [bytes(m.pack(packer(sysid=i + 1))) for i, m in enumerate(sample_messages()[:4])]
    w = TlogWriter(path)

    def worker(i):
        for k in range(200):
            w.write(T0 + k * 1000, raws[i])

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=10)
    w.close()
    reader = TlogReader(path)
    assert len(list(reader)) == 800 and reader.bad_bytes == 0


def test_writer_import_does_not_need_pymavlink():
    code = (
        "import sys, formats.tlog as t; "
        "assert 'pymavlink' not in sys.modules, 'pymavlink imported'; "
        "assert 'numpy' not in sys.modules, 'numpy imported'; print(t.TlogWriter.__name__)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "TlogWriter"


def test_empty_and_garbage_files_are_format_errors(tmp_path):
    empty = tmp_path / "empty.tlog"
    empty.write_bytes(b"")
    with pytest.raises(TlogFormatError, match="empty tlog"):
        load_tlog(empty)
    junk = tmp_path / "junk.tlog"
    junk.write_bytes(b"this is not a telemetry log\n" * 20)
    with pytest.raises(TlogFormatError, match="not a tlog"):
        load_tlog(junk)


@needs_real_tlog
def test_reads_the_real_arducopter_mavlink1_tlog():
    reader = TlogReader(REAL_TLOG)
    records = list(reader)
    assert len(records) == 2632 and reader.messages == 2632
    assert (reader.bad_bytes, reader.bad_chunks, reader.unknown) == (0, 0, 0)
    assert all(r.raw[0] == 0xFE for r in records)  # MAVLink 1 throughout
    span = (records[-1].timestamp_us - records[0].timestamp_us) * 1e-6
    assert span == pytest.approx(52.466, abs=0.01)
    log = load_tlog(REAL_TLOG)
    vehicle = log.vehicle()
    assert (vehicle.sysid, vehicle.compid, vehicle.type, vehicle.autopilot) == (1, 1, 2, 3)
    assert len(log.from_system(255)) == 54 and len(log.from_system(1)) == 2578
    # Same records as pymavlink's own tlog reader.
    pm = mavutil.mavlink_connection(REAL_TLOG)
    theirs = []
    while (msg := pm.recv_msg()) is not None:
        theirs.append((round(msg._timestamp * 1e6), msg.get_type()))
    pm.close()
    assert theirs == [(r.timestamp_us, r.msg.get_type()) for r in records]


def test_timestamp_is_big_endian_microseconds(tmp_path):
    path = tmp_path / "be.tlog"
    raw = sample_messages()[0].pack(packer())
    with TlogWriter(path) as w:
        w.write(0x0102030405060708, raw)
    data = path.read_bytes()
    assert struct.unpack(">Q", data[:8])[0] == 0x0102030405060708
    assert data[8:] == bytes(raw)
