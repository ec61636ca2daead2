"""gcs_tools --signing-key for record, replay and can-monitor (mavcan:) against a vehicle
process started with --signing-key: real pymavlink, loopback UDP, the vehicle at speedup 1
(stream rates in wall seconds). Each subcommand is also run without the key (or with
another one) first, to show that what the keyed run gets is due to the key."""

from __future__ import annotations

import re
import subprocess
import sys
import time

import pytest
from pymavlink import mavutil
from test_signing_udp import KEY, start
from test_udp_flights import ROOT, stop

from autopilot.sitl.pytest_plugin import free_udp_port
from gcs_tools.tlog import load_tlog

pytestmark = pytest.mark.e2e
OTHER_KEY = bytes(range(1, 33))


def tool(*args: str, key: str | None = None, timeout: float = 60.0) -> subprocess.CompletedProcess:
    argv = [sys.executable, "-m", "gcs_tools", *(["--signing-key", key] if key else []), *args]
    return subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def vehicle(tmp_path_factory):
    """(port, tmp dir) of a quadcopter with KEY, a DroneCAN mirror on a virtual bus."""
    tmp = tmp_path_factory.mktemp("keyed")
    (tmp / "key").write_bytes(KEY)
    (tmp / "other").write_bytes(OTHER_KEY)
    port = free_udp_port()
    v = start(port, tmp, "--can", "virtual:e2e-signed-mavcan", speedup=1)
    try:
        assert "CAN: DroneCAN node 10" in v.stderr.readline()
        yield port, tmp
    finally:
        rc, err = stop(v)
    assert rc == 0, err


def signed(raw: bytes) -> bool:
    return raw[0] == 0xFD and bool(raw[2] & 0x01)


def attitude_hz(path: str) -> float:
    """ATTITUDE per wall second recorded from 1 s after our REQUEST_DATA_STREAM on."""
    t = load_tlog(path)
    req = [ts for ts, m in t.records if m.get_type() == "REQUEST_DATA_STREAM"]
    assert req, "no REQUEST_DATA_STREAM sent"
    start_us = req[0] + 1_000_000
    att = [ts for ts, m in t.records if m.get_type() == "ATTITUDE" and ts >= start_us]
    end_us = t.records[-1][0]
    assert end_us - start_us > 1_500_000, "recording too short"
    return len(att) / ((end_us - start_us) * 1e-6)


@pytest.fixture(scope="module")
def recordings(vehicle):
    """Three recordings at --rate 1 from the keyed vehicle: no key, another key, the key.
    In this order: the keyed run's stream request changes the link's rates."""
    port, tmp = vehicle
    out = {}
    for name, key, seconds in (("nokey", None, 7.0), ("other", "other", 3.0), ("key", "key", 7.0)):
        path = str(tmp / f"{name}.tlog")
        r = tool(
            "record", path, "--connect", f"udpout:127.0.0.1:{port}", "--rate", "1", "--duration", str(seconds),
            key=str(tmp / key) if key else None,
        )  # fmt: skip
        assert r.returncode == 0, r.stdout + r.stderr
        out[name] = (path, r.stdout)
    return out


def test_record_with_the_key_signs_its_requests_and_keeps_only_signed_frames(recordings):
    # without a key pymavlink takes the vehicle's signed frames unchecked, but the vehicle
    # ignores our unsigned stream request: ATTITUDE stays at its default 10 Hz
    path, text = recordings["nokey"]
    assert "vehicles: 1" in text, text
    assert attitude_hz(path) > 4.0
    # another key: every vehicle frame fails pymavlink's check; nothing of the vehicle kept
    path, text = recordings["other"]
    assert "vehicles: none" in text and re.search(r"; [1-9]\d* bad data", text), text
    assert all(m.get_srcSystem() == 255 for _ts, m in load_tlog(path).records)
    # the key: the vehicle obeys the signed request for 1 Hz, and every frame both ways is signed
    path, text = recordings["key"]
    assert "vehicles: 1" in text and "bad data" not in text, text
    records = load_tlog(path).records
    ours = [m for _ts, m in records if m.get_srcSystem() == 255]
    theirs = [m for _ts, m in records if m.get_srcSystem() == 1]
    assert len(ours) >= 4 and len(theirs) >= 20
    assert all(signed(bytes(m.get_msgbuf())) for m in ours + theirs)
    assert attitude_hz(path) < 2.0


def test_replay_with_a_key_re_signs_the_vehicles_signed_frames(recordings, vehicle):
    _port, tmp = vehicle
    path, _text = recordings["key"]  # the vehicle's frames in it are signed with KEY
    sent = sum(1 for _ts, m in load_tlog(path).records if m.get_srcSystem() == 1)
    got = {}
    for name, key in (("as recorded", None), ("re-signed", "other")):
        port = free_udp_port()
        gcs = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", dialect="ardupilotmega")
        gcs.setup_signing(OTHER_KEY, sign_outgoing=True)  # a GCS that requires OTHER_KEY
        try:
            r = tool(
                "replay", path, "--mavlink", f"udpout:127.0.0.1:{port}", "--speed", "0", key=key and str(tmp / key)
            )
            assert r.returncode == 0, r.stdout + r.stderr
            assert f"sent {sent} packets of vehicle sysid 1" in r.stdout, r.stdout
            good = bad = 0
            end = time.monotonic() + 3.0
            while good + bad < sent and time.monotonic() < end:
                m = gcs.recv_match(blocking=True, timeout=0.2)
                if m is not None:
                    good, bad = good + (m.get_type() != "BAD_DATA"), bad + (m.get_type() == "BAD_DATA")
            got[name] = (good, bad)
        finally:
            gcs.close()
    assert got["as recorded"] == (0, sent)  # signed with KEY: OTHER_KEY's GCS takes none
    assert got["re-signed"] == (sent, 0)


def test_can_monitor_over_mavlink_with_the_key_gets_the_mirror(vehicle):
    port, tmp = vehicle
    bus = f"mavcan:udpout:127.0.0.1:{port}"
    # unsigned MAV_CMD_CAN_FORWARD: ignored, no CAN_FRAME comes
    r = tool("can-monitor", "--bus", bus, "--duration", "3")
    assert r.returncode == 0 and "0 transfers" in r.stdout, r.stdout + r.stderr
    r = tool("can-monitor", "--bus", bus, "--count", "3", key=str(tmp / "key"), timeout=40)
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.search(r"RawCommand n10 .*esc \d+ \d+ \d+ \d+", r.stdout), r.stdout
    assert "NodeStatus n10" in r.stdout
