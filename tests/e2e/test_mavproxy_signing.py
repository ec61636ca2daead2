"""MAVProxy's `signing setup PASSPHRASE` against the vehicle, over loopback UDP: MAVProxy
(run non-interactively, bounded, killed at the end) sends SETUP_SIGNING; from then on the
vehicle signs every frame, ignores an unsigned peer's PARAM_SET, and a pymavlink client
keyed with SHA-256 of the same passphrase (as MAVProxy derives it) reads and writes
parameters and gets COMMAND_ACKs."""

from __future__ import annotations

import hashlib
import importlib.util
import os
import subprocess
import time

import pytest
from pymavlink import mavutil
from test_udp_flights import ROOT

from autopilot.sitl.processes import module_argv, spawn_vehicle
from autopilot.sitl.pytest_plugin import free_udp_port

pytestmark = [
    pytest.mark.e2e,
    pytest.mark.skipif(
        importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy is not importable (pip install MAVProxy)"
    ),
]

PASSPHRASE = "correct-horse-battery"
M = mavutil.mavlink


def recv_until(c, pred, timeout: float):
    """The first message for which pred(msg) is true within timeout seconds, else None."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        msg = c.recv_match(blocking=True, timeout=0.2)
        if msg is not None and msg.get_type() != "BAD_DATA" and pred(msg):
            return msg
    return None


def read_param(c, name: str, timeout: float = 5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        c.mav.param_request_read_send(1, 1, name.encode(), -1)
        pv = recv_until(c, lambda m: m.get_type() == "PARAM_VALUE" and m.param_id == name, 0.5)
        if pv is not None:
            return pv
    return None


def test_mavproxy_signing_setup_then_only_the_keyed_client_is_heard(tmp_path):
    mp_port, gcs_port = free_udp_port(), free_udp_port()
    vehicle = spawn_vehicle(
        f"udpin:127.0.0.1:{mp_port}",
        f"udpin:127.0.0.1:{gcs_port}",
        speedup=1,
        duration_s=300,
        extra=("--seed", "1", "--param-save", str(tmp_path / "p.parm")),
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
    )
    home = tmp_path / "home"
    home.mkdir()
    env = dict(os.environ, HOME=str(home))  # no ~/.mavproxy keys or scripts of the user
    mavproxy = None
    peer = keyed = None
    try:
        # an unsigned peer (sysid 250) is heard before signing is set up
        peer = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{gcs_port}", source_system=250, source_component=190, dialect="ardupilotmega"
        )
        peer.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        before = read_param(peer, "WPNAV_SPEED", timeout=30)
        assert before is not None, "vehicle did not answer an unsigned peer before signing"
        assert not before.get_msgbuf()[2] & 1, "vehicle signs before any key was set"

        # MAVProxy runs --cmd before it has heard the vehicle, so it must send to a known
        # address (udpout to the vehicle's udpin) with the target named
        mavproxy = subprocess.Popen(
            module_argv(
                "MAVProxy.mavproxy",
                f"--master=udpout:127.0.0.1:{mp_port}",
                "--target-system=1",
                "--target-component=1",
                "--daemon",
                "--non-interactive",
                "--no-state",
                f"--state-basedir={tmp_path}",
                "--default-modules=signing",
                f"--cmd=signing setup {PASSPHRASE}",
            ),
            cwd=str(tmp_path),
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )

        # the vehicle's frames to the peer become signed once MAVProxy's SETUP_SIGNING lands
        signed = recv_until(peer, lambda m: m.get_srcSystem() == 1 and bool(m.get_msgbuf()[2] & 1), 60)
        if signed is None:
            mavproxy.kill()
            out = mavproxy.communicate(timeout=10)[0]
            pytest.fail(f"vehicle never signed after MAVProxy's signing setup; MAVProxy said:\n{out[-2000:]}")

        # unsigned: a PARAM_SET and a read are both ignored
        peer.mav.param_set_send(1, 1, b"WPNAV_SPEED", 100.0, M.MAV_PARAM_TYPE_REAL32)
        assert read_param(peer, "WPNAV_SPEED", timeout=3) is None, "vehicle answered an unsigned request"

        # keyed with SHA-256 of the passphrase, as MAVProxy derives it
        keyed = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{gcs_port}", source_system=255, source_component=191, dialect="ardupilotmega"
        )
        keyed.setup_signing(hashlib.sha256(PASSPHRASE.encode()).digest(), sign_outgoing=True)
        keyed.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        pv = read_param(keyed, "WPNAV_SPEED", timeout=10)
        assert pv is not None, "vehicle did not answer the keyed client"
        assert pv.get_signed(), "reply not signed"
        assert pv.param_value == pytest.approx(before.param_value), "the unsigned PARAM_SET was taken"
        new = before.param_value + 123.0
        keyed.mav.param_set_send(1, 1, b"WPNAV_SPEED", new, M.MAV_PARAM_TYPE_REAL32)
        got = recv_until(
            keyed,
            lambda m: (
                m.get_type() == "PARAM_VALUE" and m.param_id == "WPNAV_SPEED" and m.param_value == pytest.approx(new)
            ),
            5,
        )
        assert got is not None and got.get_signed(), "signed PARAM_SET not applied"
        keyed.mav.command_long_send(
            1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0
        )
        ack = recv_until(keyed, lambda m: m.get_type() == "COMMAND_ACK" and m.command == M.MAV_CMD_REQUEST_MESSAGE, 5)
        assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED and ack.get_signed()
        # SIG_BAD is sent when the count changes: one more unsigned write, now the keyed
        # client is listening
        peer.mav.param_set_send(1, 1, b"WPNAV_SPEED", 100.0, M.MAV_PARAM_TYPE_REAL32)
        bad = recv_until(keyed, lambda m: m.get_type() == "NAMED_VALUE_INT" and m.name == "SIG_BAD" and m.value > 0, 5)
        assert bad is not None, "refused unsigned frames not counted in SIG_BAD"
    finally:
        for c in (peer, keyed):
            if c is not None:
                c.close()
        for p in (mavproxy, vehicle):
            if p is not None and p.poll() is None:
                p.kill()
            if p is not None:
                p.communicate(timeout=10)
