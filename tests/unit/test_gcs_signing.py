"""gcs_tools --signing-key beyond connect(): replay re-signs each recorded packet as it
sends it (real pymavlink on both ends, loopback UDP), and the subcommands that cannot use a
key refuse it with one line and exit 2."""

from __future__ import annotations

import os

os.environ.setdefault("MAVLINK20", "1")

from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402
from test_tlog_live import UdpSink, small_flight  # noqa: E402

from gcs_tools import cli  # noqa: E402

KEY = bytes(range(7, 39))
OTHER = bytes(range(40, 72))


def keyed_parser(key: bytes):
    """A receiving pymavlink codec that accepts only frames signed with `key`."""
    p = mavlink2.MAVLink(None)
    p.robust_parsing = True
    p.signing.secret_key = key
    return p


def parse(parser, datagrams):
    msgs = []
    for d in datagrams:
        msgs.extend(parser.parse_buffer(d) or [])
    return [m for m in msgs if m.get_type() != "BAD_DATA"], sum(m.get_type() == "BAD_DATA" for m in msgs)


def replay_to_sink(tmp_path, key_file: str | None):
    path, vehicle_packets = small_flight(tmp_path / "f.tlog", seconds=2.0, rate_hz=10)
    assert len(vehicle_packets) == 24  # 21 ATTITUDE, 3 HEARTBEAT
    argv = ["replay", path, "--mavlink", "", "--speed", "0"] + (["--signing-key", key_file] if key_file else [])
    with UdpSink() as sink:
        argv[3] = f"udpout:127.0.0.1:{sink.port}"
        code = cli.main(argv)
        sink.wait_for(len(vehicle_packets))
    assert code == 0
    return vehicle_packets, sink.datagrams


def test_replay_with_a_key_sends_every_vehicle_packet_signed_with_it(tmp_path):
    (tmp_path / "key").write_bytes(KEY)
    recorded, sent = replay_to_sink(tmp_path, str(tmp_path / "key"))
    assert len(sent) == len(recorded)
    good, bad = parse(keyed_parser(KEY), sent)
    assert (len(good), bad) == (len(recorded), 0)
    want, _ = parse(mavlink2.MAVLink(None), recorded)
    for g, w in zip(good, want):  # the same message from the same sender, sequence kept
        assert g.get_signed() and not w.get_signed()
        assert (g.get_srcSystem(), g.get_srcComponent(), g.get_seq()) == (
            w.get_srcSystem(),
            w.get_srcComponent(),
            w.get_seq(),
        )
        assert g.to_dict() == w.to_dict()
    # a receiver with another key takes none of them
    good, bad = parse(keyed_parser(OTHER), sent)
    assert (len(good), bad) == (0, len(recorded))


def test_replay_without_a_key_is_refused_by_a_gcs_that_requires_signing(tmp_path):
    recorded, sent = replay_to_sink(tmp_path, None)
    assert sent == recorded  # byte for byte, unsigned
    good, bad = parse(keyed_parser(KEY), sent)
    assert (len(good), bad) == (0, len(recorded))


def test_a_passphrase_file_signs_as_mavproxy_does(tmp_path):
    import hashlib

    (tmp_path / "phrase").write_text("correct horse\n")
    recorded, sent = replay_to_sink(tmp_path, str(tmp_path / "phrase"))
    good, bad = parse(keyed_parser(hashlib.sha256(b"correct horse").digest()), sent)
    assert (len(good), bad) == (len(recorded), 0)


def test_subcommands_that_send_no_mavlink_refuse_a_signing_key(tmp_path, capsys):
    (tmp_path / "key").write_bytes(KEY)
    path, _ = small_flight(tmp_path / "f.tlog", seconds=1.0)
    key = str(tmp_path / "key")
    for argv in (
        ["--signing-key", key, "summary", path],
        ["--signing-key", key, "compare", path, path],
        ["can-monitor", "--bus", "virtual:no-mavlink", "--signing-key", key, "--duration", "1"],
    ):
        capsys.readouterr()
        assert cli.main(argv) == 2, argv
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and "--signing-key" in lines[0], (argv, lines)


def test_a_bad_key_file_is_one_line_and_exit_2_for_record_replay_and_can_monitor(tmp_path, capsys):
    (tmp_path / "short").write_bytes(b"\xff" * 5)
    path, _ = small_flight(tmp_path / "f.tlog", seconds=1.0)
    bad = str(tmp_path / "short")
    for argv in (
        # bounded (--duration, a 1 s log) should the key ever be read too late
        [
            "record",
            str(tmp_path / "r.tlog"),
            "--connect",
            "udpout:127.0.0.1:9",
            "--duration",
            "1",
            "--signing-key",
            bad,
        ],
        ["replay", path, "--mavlink", "udpout:127.0.0.1:9", "--signing-key", bad],
        ["can-monitor", "--bus", "mavcan:udpout:127.0.0.1:9", "--signing-key", bad, "--duration", "1"],
        [
            "--signing-key",
            str(tmp_path / "missing"),
            "record",
            "--connect",
            "udpout:127.0.0.1:9",
            "--duration",
            "1",
            "r",
        ],
    ):
        capsys.readouterr()
        assert cli.main(argv) == 2, argv
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and "--signing-key" in lines[0], (argv, lines)


def test_replay_sends_a_mavlink1_recording_as_signed_mavlink2(tmp_path):
    from gcs_tools.tlog import TlogWriter

    v1 = mavlink2.MAVLink(None, srcSystem=3, srcComponent=1)
    packets = [mavlink2.MAVLink_heartbeat_message(2, 3, 0x51, 0, 3, 3).pack(v1, force_mavlink1=True)]
    packets += [
        mavlink2.MAVLink_attitude_message(i, 0.1, 0, 0, 0, 0, 0).pack(v1, force_mavlink1=True) for i in range(5)
    ]
    path = str(tmp_path / "v1.tlog")
    with TlogWriter(path) as w:
        for i, raw in enumerate(packets):
            assert raw[0] == 0xFE
            w.write(1_700_000_000_000_000 + i * 100_000, raw)
    (tmp_path / "key").write_bytes(KEY)
    with UdpSink() as sink:
        argv = ["replay", path, "--mavlink", f"udpout:127.0.0.1:{sink.port}", "--speed", "0"]
        assert cli.main([*argv, "--signing-key", str(tmp_path / "key")]) == 0
        sink.wait_for(len(packets))
    assert [d[0] for d in sink.datagrams] == [0xFD] * len(packets)
    good, bad = parse(keyed_parser(KEY), sink.datagrams)
    assert (len(good), bad) == (len(packets), 0)
    assert [m.get_srcSystem() for m in good] == [3] * len(packets)
    assert [m.time_boot_ms for m in good[1:]] == list(range(5))
