"""MAVLink 2 signing over loopback UDP with the real pymavlink client: a signed GCS (gcs_tools
--signing-key, pymavlink's setup_signing) flies the box mission while an unsigned peer on
the same port tries to steer and is ignored; a replayed signed frame is refused, also after
a restart (the stream timestamps are stored beside --param-save)."""

from __future__ import annotations

import json
import os
import threading
import time

import pytest
from pymavlink import mavutil
from test_udp_flights import MISSIONS, ROOT, stop

from autopilot.sitl.processes import module_argv, run_captured, spawn_vehicle
from autopilot.sitl.pytest_plugin import free_udp_port

pytestmark = pytest.mark.e2e
import subprocess  # noqa: E402

KEY = bytes(range(100, 132))


def start(port: int, tmp_path, *extra: str, speedup: float = 10) -> subprocess.Popen:
    opts = ["--seed", "1", "--signing-key", str(tmp_path / "key"), "--param-save", str(tmp_path / "p.parm"), *extra]
    return spawn_vehicle(f"udpin:127.0.0.1:{port}", speedup=speedup, duration_s=600, extra=opts, cwd=ROOT)


def signed_conn(port: int, sysid: int = 255):
    c = mavutil.mavlink_connection(
        f"udpout:127.0.0.1:{port}", source_system=sysid, source_component=190, dialect="ardupilotmega"
    )
    c.setup_signing(KEY, sign_outgoing=True)
    return c


def wait_hb(c, timeout: float = 20.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        c.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        hb = c.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if hb is not None and hb.get_srcSystem() == 1:
            return hb
    raise AssertionError("no HEARTBEAT")


def read_param(c, name: str, timeout: float = 10.0) -> float:
    """The value now: what is queued from before is drained first."""
    while c.recv_match(blocking=False) is not None:
        pass
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        c.mav.param_request_read_send(1, 1, name.encode(), -1)
        pv = c.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.5)
        if pv is not None and pv.param_id == name:
            return pv.param_value
    raise AssertionError(f"no PARAM_VALUE {name}")


class UnsignedPeer(threading.Thread):
    """Another program on the vehicle's port, sysid 250, without the key: it changes a
    parameter, forces a disarm, asks for LAND and clears the mission, twice a second."""

    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        self.c = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=250, source_component=190, dialect="ardupilotmega"
        )
        self.stop_event = threading.Event()
        self.sent = 0
        self.replies: list[str] = []  # COMMAND_ACK / PARAM_VALUE / MISSION_ACK addressed to it
        self.telemetry = 0

    def run(self) -> None:
        mav = self.c.mav
        while not self.stop_event.is_set():
            mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            mav.param_set_send(1, 1, b"WPNAV_SPEED", 100.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
            mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 21196, 0, 0, 0, 0, 0)
            mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_NAV_LAND, 0, 0, 0, 0, 0, 0, 0, 0)
            mav.mission_clear_all_send(1, 1)
            self.sent += 5
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                m = self.c.recv_match(blocking=True, timeout=0.1)
                if m is None:
                    continue
                self.telemetry += 1
                if m.get_type() in ("COMMAND_ACK", "MISSION_ACK") and getattr(m, "target_system", 0) == 250:
                    self.replies.append(str(m))

    def close(self) -> None:
        self.stop_event.set()
        self.join(5)
        self.c.close()


def test_signed_gcs_flies_the_box_while_an_unsigned_peer_is_ignored(tmp_path):
    (tmp_path / "key").write_bytes(KEY)
    port = free_udp_port()
    v = start(port, tmp_path)
    peer = UnsignedPeer(port)
    try:
        time.sleep(1.0)
        peer.start()
        r = run_captured(
            module_argv(
                "gcs_tools",
                "fly-mission",
                os.path.join(MISSIONS, "quad_box_30m.waypoints"),
                "--signing-key",
                str(tmp_path / "key"),
                "--connect",
                f"udpout:127.0.0.1:{port}",
                "--timeout",
                "150",
            ),
            cwd=ROOT,
            timeout=170,
        )
        r_connect = r
        peer.close()
        c = signed_conn(port)
        wait_hb(c)
        speed = read_param(c, "WPNAV_SPEED")
        c.close()
    finally:
        if peer.is_alive():
            peer.close()
        rc, err = stop(v)
    assert r_connect.returncode == 0, r_connect.stdout + r_connect.stderr
    assert "reached" in r_connect.stdout
    assert peer.sent >= 20 and peer.telemetry > 0  # it heard the vehicle: reads stay open
    assert peer.replies == [], f"the unsigned peer was answered: {peer.replies[:3]}"
    assert speed != 100.0, "the unsigned PARAM_SET was applied"
    assert rc == 0, err


def _signed_param_set(c, name: str, value: float) -> bytes:
    """The frame pymavlink would send, signed, kept for a replay."""
    msg = c.mav.param_set_encode(1, 1, name.encode(), value, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
    return bytes(msg.pack(c.mav))


def test_a_replayed_signed_frame_is_refused_before_and_after_a_restart(tmp_path):
    (tmp_path / "key").write_bytes(KEY)
    port = free_udp_port()
    v = start(port, tmp_path, speedup=5)
    try:
        c = signed_conn(port)
        wait_hb(c)
        first = _signed_param_set(c, "WPNAV_SPEED", 700.0)
        c.write(first)
        time.sleep(0.5)
        assert read_param(c, "WPNAV_SPEED") == 700.0
        c.mav.param_set_send(1, 1, b"WPNAV_SPEED", 800.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
        time.sleep(0.5)
        c.write(first)  # replay: same timestamp
        time.sleep(0.5)
        assert read_param(c, "WPNAV_SPEED") == 800.0
        c.close()
    finally:
        rc, err = stop(v)
    assert rc == 0, err
    store = json.loads((tmp_path / "p.parm.signing").read_text())
    assert store["key"] == KEY.hex() and store["streams"], store
    v = start(port, tmp_path, speedup=5)
    try:
        c2 = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=254, source_component=190, dialect="ardupilotmega"
        )
        c2.setup_signing(KEY, sign_outgoing=True, link_id=200)
        wait_hb(c2)
        assert read_param(c2, "WPNAV_SPEED") == 800.0  # kept by --param-save
        c2.write(first)  # the old capture, into the new process
        time.sleep(0.8)
        assert read_param(c2, "WPNAV_SPEED") == 800.0
        c2.close()
    finally:
        rc, err = stop(v)
    assert rc == 0, err
    assert not [n for n in os.listdir(tmp_path) if ".tmp" in n], os.listdir(tmp_path)
