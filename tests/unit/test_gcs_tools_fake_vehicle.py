"""gcs_tools against a tiny in-test fake vehicle over loopback UDP.

The fake speaks MAVLink 2 through pymavlink's generated codec on 127.0.0.1 with
ephemeral ports, in a background thread. It implements just enough of
ArduCopter: mission protocol, parameters, commands, and a crude flight model
(vertical speed limited climb, waypoints "reached" after a fixed vehicle time).
Every tool call is bounded by its --timeout/deadline.
"""

from __future__ import annotations

import csv
import os
import select
import socket
import threading
import time

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402
from support import LoopbackUdpThread  # noqa: E402

from gcs_tools import cli  # noqa: E402
from gcs_tools.connect import VehicleLink  # noqa: E402
from gcs_tools.errors import (  # noqa: E402
    EXIT_LINK,
    EXIT_OK,
    EXIT_REFUSED,
    EXIT_TIMEOUT,
    LinkLostError,
    MissionError,
    MissionRejectedError,
    NoVehicleError,
    ParamError,
    ParamNotFoundError,
    ParamRefusedError,
)
from gcs_tools.fly import TRACK_CSV_COLUMNS, load_track_csv  # noqa: E402
from gcs_tools.mission import download_mission, upload_mission  # noqa: E402
from gcs_tools.params import (  # noqa: E402
    fetch_all_params,
    get_params,
    load_param_file,
    set_param,
)
from gcs_tools.waypoints import load_wpl, parse_wpl  # noqa: E402

M = mavlink2
ACCEPTED = M.MAV_RESULT_ACCEPTED

# Three small missions (written to tmp_path by the fixtures below).
TAKEOFF_SQUARE = """QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t-35.363262\t149.165237\t584.09\t1
1\t0\t3\t22\t0\t0\t0\t0\t0\t0\t15\t1
2\t0\t3\t16\t0\t0\t0\t0\t-35.3632620\t149.1654370\t15\t1
3\t0\t3\t16\t0\t0\t0\t0\t-35.3614620\t149.1654370\t20.5\t1
4\t0\t3\t16\t0\t0\t0\t0\t-35.3614620\t149.1652370\t20.5\t1
5\t0\t3\t21\t0\t0\t0\t0\t0\t0\t0\t1
"""
MIXED_FRAMES = """QGC WPL 110
0\t0\t0\t16\t0\t0\t0\t0\t47.3977419\t8.5455938\t488.1\t1
1\t0\t0\t16\t1.5\t2\t0\t45\t47.3980000\t8.5460000\t500.25\t1
2\t0\t3\t178\t1\t7.5\t-1\t0\t0\t0\t0\t1
3\t0\t10\t16\t0\t0\t0\t0\t47.3990001\t8.5470009\t12.3\t0
4\t0\t2\t177\t1\t3\t0\t0\t0\t0\t0\t1
"""
NO_TAKEOFF_HOVER = """QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t-35.363262\t149.165237\t584.09\t1
1\t0\t3\t16\t0\t0\t0\t0\t-35.3632620\t149.1654370\t8\t1
"""

FILE_TO_INT = {0: 5, 3: 6, 10: 11}


# FakeVehicle's behaviour knobs (keyword options, kept as attributes): by default a vehicle that
# accepts everything; gps_lock_s is wall s with no fix (AUTO is refused meanwhile).
FAKE_OPTIONS = dict(
    request_int=False,
    ignore_counts=0,
    upload_result=M.MAV_MISSION_ACCEPTED,
    arm_refusals=0,
    takeoff_result=ACCEPTED,
    climb_rate=5.0,
    wp_time=0.5,
    greeting=None,
    mav_type=M.MAV_TYPE_QUADROTOR,
    gps_lock_s=0.0,
)


class FakeVehicle(LoopbackUdpThread):
    """Minimal ArduCopter stand-in on 127.0.0.1 (runs in a thread); options: FAKE_OPTIONS."""

    def __init__(
        self,
        *,
        gcs_port=None,
        speedup=1.0,
        params=None,
        drop_item_requests=(),
        drop_param_indices=(),
        param_limits=None,
        **options,
    ):
        unknown = set(options) - set(FAKE_OPTIONS)
        if unknown:
            raise TypeError(f"unknown FakeVehicle options: {sorted(unknown)}")
        super().__init__()
        self.peer = ("127.0.0.1", gcs_port) if gcs_port else None
        self.fixed_peer = self.peer is not None
        self.mav = M.MAVLink(self, srcSystem=1, srcComponent=1)
        self.parser = M.MAVLink(None)
        self.speedup = speedup
        self.params = dict(
            params
            if params is not None
            else {
                "RTL_ALT": (1500.0, M.MAV_PARAM_TYPE_INT32),
                "WPNAV_SPEED": (1000.0, M.MAV_PARAM_TYPE_REAL32),
                "ANGLE_MAX": (3000.0, M.MAV_PARAM_TYPE_INT16),
                "ATC_RAT_RLL_P": (0.135, M.MAV_PARAM_TYPE_REAL32),
                "FS_GCS_ENABLE": (0.0, M.MAV_PARAM_TYPE_INT8),
            }
        )
        vars(self).update({**FAKE_OPTIONS, **options})
        self.drop_item_requests = set(drop_item_requests)
        self.drop_param_indices = set(drop_param_indices)
        self.param_limits = dict(param_limits or {})
        self.auto_mode = 10 if self.mav_type == M.MAV_TYPE_FIXED_WING else 3
        # observable state
        self.received = []
        self.counts_seen = 0
        self.mission = []  # wire tuples as received in MISSION_ITEM_INT
        self.upload_requests = []
        self.download_acked = False
        self.commands = []
        self.intervals = {}
        self.setpoints = []
        self.takeoff_alts = []
        self.arm_attempts = 0
        self.heartbeat_enabled = True
        self._stalled_until = 0.0
        # flight state
        self.armed = False
        self.mode = 0
        self.alt = 0.0
        self.target_alt = None
        self.lat, self.lon = -353632620, 1491652370
        self.vz = 0.0
        self.running = False
        self.current = 0
        self.wp_timer = 0.0
        self.landed = True
        # threading
        self._upload = None
        self.error = None
        self._t0 = time.monotonic()
        self._last_step = self._t0
        self._next = {}

    # -- plumbing ----------------------------------------------------------------

    def write(self, buf):
        if self.peer is not None:
            self.sock.sendto(buf, self.peer)

    @property
    def url(self):
        return f"udpout:127.0.0.1:{self.port}"

    def __exit__(self, *exc):
        super().__exit__(*exc)
        assert not self._thread.is_alive(), "fake vehicle thread did not stop"
        if self.error is not None and exc[0] is None:
            raise self.error

    def boot_ms(self):
        return int((time.monotonic() - self._t0) * self.speedup * 1000)

    def stall(self, seconds: float) -> None:
        """Neither read nor send for `seconds` of wall time (a vehicle process starved of CPU);
        what arrives meanwhile waits in the socket. Returns once the stall has begun."""
        self._stalled_until = time.monotonic() + seconds
        time.sleep(0.05)  # the thread may be inside one select() of 5 ms

    def _run(self):
        try:
            while not self._stop.is_set():
                if time.monotonic() < self._stalled_until:
                    time.sleep(0.005)
                    continue
                ready, _, _ = select.select([self.sock], [], [], 0.005)
                if ready:
                    data, addr = self.sock.recvfrom(65535)
                    if not self.fixed_peer:
                        self.peer = addr  # answer the latest GCS socket
                    for msg in self.parser.parse_buffer(data) or []:
                        self.received.append(msg)
                        self._handle(msg)
                self._step()
        except Exception as exc:  # surfaced in __exit__
            self.error = exc

    def gps_locked(self):
        return time.monotonic() - self._t0 >= self.gps_lock_s

    def _every(self, key, period_s, now):
        due = self._next.get(key, 0.0)
        if now >= due:
            self._next[key] = now + period_s
            return True
        return False

    # -- telemetry and flight model --------------------------------------------------

    def _step(self):
        wall = time.monotonic()
        dt = (wall - self._last_step) * self.speedup
        self._last_step = wall
        vt = self.boot_ms() / 1000.0
        self._fly(dt)
        if self.heartbeat_enabled and self._every("hb", 0.2, wall):
            base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (M.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)
            self.mav.heartbeat_send(
                self.mav_type,
                M.MAV_AUTOPILOT_ARDUPILOTMEGA,
                base,
                self.mode,
                M.MAV_STATE_ACTIVE if self.armed else M.MAV_STATE_STANDBY,
            )
        if self.peer is None:
            return
        if self._every("gpi", 0.1, vt):
            self.mav.global_position_int_send(
                self.boot_ms(),
                self.lat,
                self.lon,
                int((584.09 + self.alt) * 1000),
                int(self.alt * 1000),
                0,
                0,
                int(-self.vz * 100),
                9000,
            )
            self.mav.local_position_ned_send(self.boot_ms(), 1.0, 2.0, -self.alt, 0, 0, -self.vz)
        if self._every("ess", 0.5, vt):
            landed = M.MAV_LANDED_STATE_ON_GROUND if self.landed else M.MAV_LANDED_STATE_IN_AIR
            self.mav.extended_sys_state_send(M.MAV_VTOL_STATE_MC, landed)
        if self._every("slow", 1.0, vt):
            self.mav.vfr_hud_send(0, 1.5, 90, 50, self.alt, self.vz)
            self.mav.gps_raw_int_send(0, 3 if self.gps_locked() else 1, self.lat, self.lon, 0, 100, 100, 0, 0, 10)
            self.mav.sys_status_send(0, 0, 0, 0, 12600, 100, 87, 0, 0, 0, 0, 0, 0)
            self.mav.system_time_send(0, self.boot_ms())
            if self.mission:
                self.mav.mission_current_send(self.current, len(self.mission))

    def _fly(self, dt):
        if self.armed and self.target_alt is not None:
            error = self.target_alt - self.alt
            step = max(-self.climb_rate * dt, min(self.climb_rate * dt, error))
            self.alt += step
            self.vz = step / dt if dt > 0 else 0.0
            if self.alt > 0.05:
                self.landed = False
        if self.running and self.armed:
            self._mission_step(dt)

    def _mission_step(self, dt):
        if self.current >= len(self.mission):
            return
        seq, frame, command, _cur, _auto, p1, p2, p3, p4, x, y, z = self.mission[self.current]
        if command in (M.MAV_CMD_NAV_LAND, M.MAV_CMD_NAV_RETURN_TO_LAUNCH):
            self.target_alt = 0.0
            if self.alt <= 0.01:
                self.landed = True
                self.running = False
                self.mav.statustext_send(M.MAV_SEVERITY_INFO, b"Land complete")
                self.armed = False
                self.mode = 9 if command == M.MAV_CMD_NAV_LAND else 6
            return
        self.target_alt = z
        if abs(self.alt - z) > 0.3:
            return
        self.wp_timer += dt
        if self.wp_timer < self.wp_time:
            return
        self.wp_timer = 0.0
        if x or y:
            self.lat, self.lon = x, y
        self.mav.mission_item_reached_send(seq)
        self.current += 1
        self.mav.mission_current_send(self.current, len(self.mission))

    # -- message handling ------------------------------------------------------------

    def _handle(self, msg):
        mtype = msg.get_type()
        if getattr(msg, "target_system", 1) not in (0, 1):
            return
        handler = getattr(self, "_on_" + mtype.lower(), None)
        if handler is not None:
            handler(msg)

    def _ack(self, msg, result):
        self.mav.command_ack_send(msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())

    def _on_command_long(self, msg):
        self.commands.append((msg.command, msg.param1, msg.param2, msg.param7))
        cmd = msg.command
        if cmd == M.MAV_CMD_DO_SET_MODE:
            if int(msg.param2) == self.auto_mode and not self.gps_locked():
                self.mav.statustext_send(M.MAV_SEVERITY_WARNING, b"Mode change failed: AUTO requires position")
                self._ack(msg, M.MAV_RESULT_FAILED)
                return
            self.mode = int(msg.param2)
            self._ack(msg, ACCEPTED)
        elif cmd == M.MAV_CMD_COMPONENT_ARM_DISARM:
            if msg.param1 == 1:
                self.arm_attempts += 1
                if self.arm_refusals > 0:
                    self.arm_refusals -= 1
                    self.mav.statustext_send(M.MAV_SEVERITY_CRITICAL, b"PreArm: Need 3D Fix")
                    self._ack(msg, M.MAV_RESULT_FAILED)
                    return
                self.armed = True
            else:
                self.armed = False
            self._ack(msg, ACCEPTED)
        elif cmd == M.MAV_CMD_NAV_TAKEOFF:
            if self.takeoff_result != ACCEPTED or not self.armed:
                self._ack(msg, self.takeoff_result if self.armed else M.MAV_RESULT_FAILED)
                return
            self.takeoff_alts.append(msg.param7)
            self.target_alt = msg.param7
            self._ack(msg, ACCEPTED)
        elif cmd == M.MAV_CMD_MISSION_START:
            if self.mode != self.auto_mode or not self.armed:
                self._ack(msg, M.MAV_RESULT_FAILED)
                return
            self.running = True
            self.current = 1
            self.mav.mission_current_send(self.current, len(self.mission))
            self._ack(msg, ACCEPTED)
        elif cmd == M.MAV_CMD_SET_MESSAGE_INTERVAL:
            self.intervals[int(msg.param1)] = msg.param2
            self._ack(msg, ACCEPTED)
        else:
            self._ack(msg, M.MAV_RESULT_UNSUPPORTED)

    def _on_request_data_stream(self, msg):
        if self.greeting:
            self.mav.statustext_send(M.MAV_SEVERITY_NOTICE, self.greeting.encode())
            self.greeting = None

    def _on_set_position_target_global_int(self, msg):
        self.setpoints.append(msg)
        if self.mode == 4:
            self.target_alt = msg.alt

    def _on_set_position_target_local_ned(self, msg):
        self.setpoints.append(msg)
        if self.mode == 4:
            self.target_alt = -msg.z

    # mission protocol
    def _request(self, seq):
        self.upload_requests.append(seq)
        send = self.mav.mission_request_int_send if self.request_int else self.mav.mission_request_send
        send(255, 190, seq, 0)

    def _on_mission_count(self, msg):
        self.counts_seen += 1
        if self.ignore_counts > 0:
            self.ignore_counts -= 1
            return
        self._upload = {"count": msg.count, "items": []}
        if msg.count == 0:
            self.mission = []
            self.mav.mission_ack_send(255, 190, M.MAV_MISSION_ACCEPTED, 0)
        else:
            self._request(0)

    def _on_mission_item_int(self, msg):
        up = self._upload
        if up is None or msg.seq != len(up["items"]):
            return
        up["items"].append(
            (
                msg.seq,
                msg.frame,
                msg.command,
                msg.current,
                msg.autocontinue,
                msg.param1,
                msg.param2,
                msg.param3,
                msg.param4,
                msg.x,
                msg.y,
                msg.z,
            )
        )
        if len(up["items"]) < up["count"]:
            self._request(len(up["items"]))
            return
        self._upload = None
        if self.upload_result == M.MAV_MISSION_ACCEPTED:
            self.mission = up["items"]
        self.mav.mission_ack_send(255, 190, self.upload_result, 0)

    def _on_mission_request_list(self, msg):
        self.mav.mission_count_send(255, 190, len(self.mission), 0)

    def _on_mission_request_int(self, msg):
        if msg.seq in self.drop_item_requests:
            self.drop_item_requests.discard(msg.seq)
            return
        if msg.seq >= len(self.mission):
            self.mav.mission_ack_send(255, 190, M.MAV_MISSION_INVALID_SEQUENCE, 0)
            return
        seq, frame, command, cur, auto, p1, p2, p3, p4, x, y, z = self.mission[msg.seq]
        self.mav.mission_item_int_send(255, 190, seq, frame, command, cur, auto, p1, p2, p3, p4, x, y, z, 0)

    def _on_mission_ack(self, msg):
        self.download_acked = True

    # parameters
    def _send_param(self, name):
        names = list(self.params)
        value, ptype = self.params[name]
        self.mav.param_value_send(name.encode(), value, ptype, len(names), names.index(name))

    def _on_param_request_read(self, msg):
        names = list(self.params)
        if msg.param_index >= 0:
            if msg.param_index < len(names):
                self._send_param(names[msg.param_index])
        elif msg.param_id in self.params:
            self._send_param(msg.param_id)

    def _on_param_request_list(self, msg):
        for index, name in enumerate(self.params):
            if index in self.drop_param_indices:
                continue
            self._send_param(name)
        self.drop_param_indices = set()

    def _on_param_set(self, msg):
        if msg.param_id not in self.params:
            return
        value = msg.param_value
        if msg.param_id in self.param_limits:
            low, high = self.param_limits[msg.param_id]
            value = max(low, min(high, value))
        self.params[msg.param_id] = (value, self.params[msg.param_id][1])
        self._send_param(msg.param_id)


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def open_link(fake, **kw):
    link = VehicleLink(fake.url, **kw)
    link.set_deadline(20.0, what="test")
    link.wait_vehicle(timeout=5.0)
    return link


def fly_mission(path, fake, timeout_s: int, *extra: str) -> int:
    """`gcs_tools fly-mission` (in process) against the fake vehicle; returns the exit code."""
    return cli.main(["fly-mission", str(path), "--connect", fake.url, "--timeout", str(timeout_s), *extra])


def mission_file(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def expected_wire(item):
    frame = FILE_TO_INT.get(item.frame, item.frame)
    return (
        item.seq,
        frame,
        item.command,
        item.current,
        item.autocontinue,
        item.param1,
        item.param2,
        item.param3,
        item.param4,
        int(round(item.lat_deg * 1e7)),
        int(round(item.lon_deg * 1e7)),
        item.alt_m,
    )


def assert_wire_matches(wire, items):
    assert len(wire) == len(items)
    for got, item in zip(wire, items):
        want = expected_wire(item)
        assert got[:5] == want[:5]
        assert got[5:9] == pytest.approx(want[5:9], rel=1e-6, abs=1e-6)
        assert got[9:11] == want[9:11]  # lat/lon ints exact
        assert got[11] == pytest.approx(want[11], rel=1e-6)


# -- connection -------------------------------------------------------------------


def test_wait_vehicle_udpin_and_gcs_heartbeat():
    port = free_udp_port()
    with FakeVehicle(gcs_port=port) as fake:
        link = VehicleLink(f"udpin:127.0.0.1:{port}", link_timeout=5)
        try:
            hb = link.wait_vehicle(timeout=5)
            assert hb.autopilot == M.MAV_AUTOPILOT_ARDUPILOTMEGA
            assert link.mode == "STABILIZE" and not link.armed
            assert link.recv(types=(), timeout=1.3) is None  # just run the loop
        finally:
            link.close()
    gcs_hbs = [m for m in fake.received if m.get_type() == "HEARTBEAT"]
    assert gcs_hbs, "GCS sent no heartbeat"
    assert all(m.type == M.MAV_TYPE_GCS and m.autopilot == M.MAV_AUTOPILOT_INVALID for m in gcs_hbs)
    assert {(m.get_srcSystem(), m.get_srcComponent()) for m in gcs_hbs} == {(255, 190)}
    # About one per wall second (the first goes out immediately).
    assert 2 <= len(gcs_hbs) <= 3


def test_no_vehicle_raises():
    port = free_udp_port()
    link = VehicleLink(f"udpin:127.0.0.1:{port}")
    try:
        with pytest.raises(NoVehicleError, match="no HEARTBEAT"):
            link.wait_vehicle(timeout=0.5)
    finally:
        link.close()


def test_request_streams_sets_intervals():
    with FakeVehicle() as fake:
        link = open_link(fake)
        try:
            accepted = link.request_streams()
        finally:
            link.close()
    assert accepted == {33: True, 245: True}
    assert fake.intervals == {33: pytest.approx(100000), 245: pytest.approx(500000)}
    streams = [m for m in fake.received if m.get_type() == "REQUEST_DATA_STREAM"]
    assert [(s.req_stream_id, s.req_message_rate, s.start_stop) for s in streams] == [(0, 4, 1)]


# -- mission upload / download ----------------------------------------------------


@pytest.mark.parametrize("request_int", [False, True])
def test_upload_sends_every_item_as_mission_item_int(tmp_path, request_int):
    items = load_wpl(mission_file(tmp_path, "mixed.waypoints", MIXED_FRAMES))
    with FakeVehicle(request_int=request_int) as fake:
        link = open_link(fake)
        try:
            upload_mission(link, items)
        finally:
            link.close()
    assert fake.upload_requests == [0, 1, 2, 3, 4]
    assert_wire_matches(fake.mission, items)
    frames = [w[1] for w in fake.mission]
    assert frames == [5, 5, 6, 11, 2]
    sent = [m for m in fake.received if m.get_type() == "MISSION_ITEM_INT"]
    assert all(m.mission_type == 0 and m.target_system == 1 and m.target_component == 1 for m in sent)


def test_upload_resends_count_when_ignored(tmp_path):
    items = parse_wpl(TAKEOFF_SQUARE)
    with FakeVehicle(ignore_counts=2) as fake:
        link = open_link(fake)
        try:
            t0 = time.monotonic()
            upload_mission(link, items, request_timeout=0.3)
            elapsed = time.monotonic() - t0
        finally:
            link.close()
    assert fake.counts_seen == 3
    assert 0.5 < elapsed < 5
    assert_wire_matches(fake.mission, items)


def test_upload_gives_up_after_count_tries_counts():
    items = parse_wpl(TAKEOFF_SQUARE)
    with FakeVehicle(ignore_counts=10) as fake:
        link = open_link(fake)
        try:
            with pytest.raises(MissionError, match="MISSION_COUNT 3 times"):
                upload_mission(link, items, request_timeout=0.2, count_tries=3)
        finally:
            link.close()
    assert fake.counts_seen == 3


def test_upload_rejected_reports_result_name():
    items = parse_wpl(TAKEOFF_SQUARE)
    with FakeVehicle(upload_result=M.MAV_MISSION_UNSUPPORTED_FRAME) as fake:
        link = open_link(fake)
        try:
            with pytest.raises(MissionRejectedError) as info:
                upload_mission(link, items)
        finally:
            link.close()
    assert info.value.result_name == "MAV_MISSION_UNSUPPORTED_FRAME"
    assert "MAV_MISSION_UNSUPPORTED_FRAME" in str(info.value)


def test_upload_then_download_round_trip(tmp_path):
    items = load_wpl(mission_file(tmp_path, "mixed.waypoints", MIXED_FRAMES))
    with FakeVehicle(drop_item_requests={2}) as fake:
        link = open_link(fake)
        try:
            upload_mission(link, items)
            got = download_mission(link, item_timeout=0.3)
            end = time.monotonic() + 2.0  # the final ack is the last datagram sent
            while not fake.download_acked and time.monotonic() < end:
                time.sleep(0.01)
        finally:
            link.close()
    assert got == items  # frames 5/6/11 back to 0/3/10, floats shortest
    assert fake.download_acked
    requests = [m.seq for m in fake.received if m.get_type() == "MISSION_REQUEST_INT"]
    assert requests == [0, 1, 2, 3, 4, 2]  # asked for together, the dropped item 2 once more


def test_download_cli_writes_wpl(tmp_path):
    src = mission_file(tmp_path, "square.waypoints", TAKEOFF_SQUARE)
    out_path = tmp_path / "down.waypoints"
    with FakeVehicle() as fake:
        assert cli.main(["--connect", fake.url, "mission", "upload", str(src), "--timeout", "10"]) == 0
        assert cli.main(["mission", "download", str(out_path), "--connect", fake.url, "--timeout", "10"]) == 0
    assert load_wpl(out_path) == load_wpl(src)
    assert out_path.read_text().startswith("QGC WPL 110\n0\t1\t0\t16\t")


def test_upload_cli_bad_file_fails_before_connecting(tmp_path, capsys):
    bad = mission_file(tmp_path, "bad.waypoints", "QGC WPL 110\n0\t1\t0\n")
    assert (
        cli.main(["mission", "upload", str(bad), "--connect", "udpout:127.0.0.1:9", "--timeout", "2"]) == 2
    )  # bad value: usage
    assert "bad.waypoints:2: expected 12 fields, got 3" in capsys.readouterr().err


# -- parameters -------------------------------------------------------------------


def test_params_get_and_set():
    with FakeVehicle(param_limits={"ANGLE_MAX": (1000, 8000)}) as fake:
        link = open_link(fake)
        try:
            assert get_params(link, ["rtl_alt", "ATC_RAT_RLL_P"]) == {
                "RTL_ALT": 1500.0,
                "ATC_RAT_RLL_P": pytest.approx(0.135),
            }
            assert set_param(link, "WPNAV_SPEED", 750.5) == 750.5
            assert set_param(link, "rtl_alt", 2500) == 2500.0
            with pytest.raises(ParamRefusedError) as info:
                set_param(link, "ANGLE_MAX", 9000, timeout=0.3)
            with pytest.raises(ParamNotFoundError, match="NO_SUCH"):
                get_params(link, ["NO_SUCH"], timeout=0.2, tries=2)
        finally:
            link.close()
    assert (info.value.requested, info.value.actual) == (9000.0, 8000.0)
    assert fake.params["WPNAV_SPEED"][0] == pytest.approx(750.5)
    assert fake.params["RTL_ALT"][0] == 2500.0
    sets = [m for m in fake.received if m.get_type() == "PARAM_SET"]
    assert [(m.param_id, m.param_type) for m in sets] == [
        ("WPNAV_SPEED", M.MAV_PARAM_TYPE_REAL32),
        ("RTL_ALT", M.MAV_PARAM_TYPE_INT32),
        ("ANGLE_MAX", M.MAV_PARAM_TYPE_INT16),
    ]


def test_retries_wait_out_a_stalled_vehicle_in_vehicle_time():
    # at speedup 10 six tries of back-off last under 1 s of wall time; a vehicle that stalls
    # for 1.5 s (stop 21: the e2e params test failed so under a load average of 10) has not
    # let any vehicle time pass, so the retries wait for it instead of giving up
    with FakeVehicle(speedup=10.0) as fake:
        link = open_link(fake)
        try:
            link.recv("GLOBAL_POSITION_INT", timeout=2.0)
            fake.stall(1.5)
            t0 = time.monotonic()
            assert set_param(link, "WPNAV_SPEED", 750.0, param_type=M.MAV_PARAM_TYPE_REAL32) == 750.0
            assert time.monotonic() - t0 >= 1.4
            fake.stall(1.5)
            assert get_params(link, ["RTL_ALT"]) == {"RTL_ALT": 1500.0}
            fake.stall(1.5)
            assert link.command_long(M.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == ACCEPTED
            # a vehicle that answers nothing but keeps talking still runs the retries out
            with pytest.raises(ParamNotFoundError):
                get_params(link, ["NO_SUCH"], timeout=0.2, tries=2)
        finally:
            link.close()


def test_a_vehicle_silent_past_the_link_timeout_is_a_lost_link():
    with FakeVehicle(speedup=10.0) as fake:
        link = open_link(fake, link_timeout=1.0)
        try:
            link.recv("GLOBAL_POSITION_INT", timeout=2.0)
            fake.stall(5.0)
            t0 = time.monotonic()
            with pytest.raises(LinkLostError):
                set_param(link, "WPNAV_SPEED", 750.0, param_type=M.MAV_PARAM_TYPE_REAL32)
            assert time.monotonic() - t0 < 3.0
        finally:
            link.close()


def test_params_set_cli_refused_exits_1(capsys):
    with FakeVehicle(param_limits={"ANGLE_MAX": (1000, 8000)}) as fake:
        assert cli.main(["params", "set", "ANGLE_MAX", "9000", "--connect", fake.url, "--timeout", "10"]) == 1
        assert cli.main(["params", "set", "ANGLE_MAX", "4500", "--connect", fake.url, "--timeout", "10"]) == 0
        assert cli.main(["params", "get", "ANGLE_MAX", "RTL_ALT", "--connect", fake.url, "--timeout", "10"]) == 0
    captured = capsys.readouterr()
    assert "refused ANGLE_MAX=9000" in captured.err and "ANGLE_MAX=8000" in captured.err
    assert captured.out.splitlines() == ["ANGLE_MAX 4500", "ANGLE_MAX 4500", "RTL_ALT 1500"]


def test_params_dump_rerequests_missing_indices(tmp_path):
    dump = tmp_path / "params.parm"
    with FakeVehicle(drop_param_indices={1, 3}) as fake:
        rc = cli.main(["params", "dump", str(dump), "--connect", fake.url, "--timeout", "15"])
    assert rc == 0
    assert dump.read_text().splitlines() == [
        "ANGLE_MAX 3000",
        "ATC_RAT_RLL_P 0.135",
        "FS_GCS_ENABLE 0",
        "RTL_ALT 1500",
        "WPNAV_SPEED 1000",
    ]
    reads = sorted(m.param_index for m in fake.received if m.get_type() == "PARAM_REQUEST_READ")
    assert reads == [1, 3]
    assert load_param_file(dump)["ATC_RAT_RLL_P"] == pytest.approx(0.135)


def test_params_dump_without_answer_fails():
    with FakeVehicle(params={}) as fake:
        link = open_link(fake)
        try:
            with pytest.raises(ParamError, match="no PARAM_VALUE"):
                fetch_all_params(link, idle=0.2)
        finally:
            link.close()


def test_params_load_sets_each(tmp_path):
    path = tmp_path / "load.parm"
    path.write_text("# tuned\nRTL_ALT 3000\nWPNAV_SPEED,500\n")
    with FakeVehicle() as fake:
        assert cli.main(["params", "load", str(path), "--connect", fake.url, "--timeout", "10"]) == 0
    assert fake.params["RTL_ALT"][0] == 3000.0
    assert fake.params["WPNAV_SPEED"][0] == 500.0


# -- flying -----------------------------------------------------------------------


def test_fly_mission_end_to_end(tmp_path, capsys):
    path = mission_file(tmp_path, "square.waypoints", TAKEOFF_SQUARE)
    track = tmp_path / "track.csv"
    with FakeVehicle(speedup=5.0, arm_refusals=1, climb_rate=10.0, wp_time=0.3) as fake:
        rc = fly_mission(path, fake, 30, "--track-csv", str(track))
    captured = capsys.readouterr()
    assert rc == EXIT_OK, captured.err
    assert_wire_matches(fake.mission, parse_wpl(TAKEOFF_SQUARE))
    assert fake.takeoff_alts == [15.0]  # first NAV_TAKEOFF in the file
    assert fake.arm_attempts == 2
    assert "vehicle: PreArm: Need 3D Fix" in captured.out
    for seq in (1, 2, 3, 4):
        assert f"mission: reached item {seq} (" in captured.out
    assert "landed and disarmed" in captured.out
    cmds = [c[0] for c in fake.commands if c[0] != M.MAV_CMD_SET_MESSAGE_INTERVAL]
    assert cmds[-3:] == [M.MAV_CMD_NAV_TAKEOFF, M.MAV_CMD_DO_SET_MODE, M.MAV_CMD_MISSION_START]
    modes = [c[2] for c in fake.commands if c[0] == M.MAV_CMD_DO_SET_MODE]
    assert modes[0] == 4 and modes[-1] == 3
    with open(track, newline="") as fh:
        header = next(csv.reader(fh))
    assert tuple(header) == TRACK_CSV_COLUMNS
    rows = load_track_csv(track)
    assert len(rows) > 20
    times = [r["time_boot_ms"] for r in rows]
    assert times == sorted(times)
    assert max(r["relative_alt_m"] for r in rows) == pytest.approx(20.5, abs=0.3)
    assert {r["mission_seq"] for r in rows} >= {1, 2, 3, 4}
    assert any(r["lat_deg"] == pytest.approx(-35.361462) for r in rows)


def test_fly_mission_plane_waits_for_gps_fix_before_auto(tmp_path, capsys):
    """A plane already flying is put in AUTO only once GPS_RAW_INT shows a 3D fix: the fake
    refuses AUTO before, as the 747 does when started a moment ago (stop 19's CI failure)."""
    path = mission_file(tmp_path, "hover.waypoints", NO_TAKEOFF_HOVER)
    with FakeVehicle(mav_type=M.MAV_TYPE_FIXED_WING, gps_lock_s=1.5, wp_time=0.1) as fake:
        fake.armed, fake.landed, fake.alt = True, False, 10.0
        t0 = time.monotonic()
        rc = fly_mission(path, fake, 15)
        auto_at = time.monotonic() - t0
    out = capsys.readouterr().out
    assert rc == EXIT_OK, out
    assert "waiting for a 3D GPS fix (GPS_FIX_TYPE_NO_FIX)" in out
    assert "requires position" not in out
    modes = [c[2] for c in fake.commands if c[0] == M.MAV_CMD_DO_SET_MODE]
    assert modes == [10]  # AUTO once, accepted
    assert auto_at >= 1.0


def test_fly_mission_takeoff_refused_exits_5(tmp_path, capsys):
    path = mission_file(tmp_path, "hover.waypoints", NO_TAKEOFF_HOVER)
    with FakeVehicle(takeoff_result=M.MAV_RESULT_DENIED) as fake:
        rc = fly_mission(path, fake, 15)
    assert rc == EXIT_REFUSED
    assert "takeoff refused: MAV_RESULT_DENIED" in capsys.readouterr().err
    takeoffs = [c for c in fake.commands if c[0] == M.MAV_CMD_NAV_TAKEOFF]
    assert takeoffs and takeoffs[0][3] == 10.0  # no NAV_TAKEOFF item: 10 m default


def test_fly_mission_overall_timeout_exits_4(tmp_path, capsys):
    path = mission_file(tmp_path, "hover.waypoints", NO_TAKEOFF_HOVER)
    with FakeVehicle(arm_refusals=1000) as fake:
        t0 = time.monotonic()
        rc = fly_mission(path, fake, 3)
        elapsed = time.monotonic() - t0
    assert rc == EXIT_TIMEOUT
    err = capsys.readouterr().err
    assert "timed out after 3 s" in err and "PreArm: Need 3D Fix" in err
    assert 2.5 < elapsed < 6
    assert fake.arm_attempts >= 1


def test_fly_mission_link_lost_exits_3(tmp_path, capsys):
    path = mission_file(tmp_path, "hover.waypoints", NO_TAKEOFF_HOVER)
    with FakeVehicle(arm_refusals=1000) as fake:
        timer = threading.Timer(1.0, lambda: setattr(fake, "heartbeat_enabled", False))
        timer.start()
        try:
            rc = fly_mission(path, fake, 20, "--link-timeout", "1.5")
        finally:
            timer.cancel()
    assert rc == EXIT_LINK
    assert "link lost" in capsys.readouterr().err


def test_altitude_ramp_follows_vehicle_time(capsys, tmp_path):
    track = tmp_path / "ramp.csv"
    speedup = 8.0
    with FakeVehicle(speedup=speedup, climb_rate=6.0) as fake:
        t0 = time.monotonic()
        rc = cli.main(
            [
                "altitude-ramp",
                "--to",
                "13",
                "--rate",
                "2",
                "--hold",
                "1",
                "--connect",
                fake.url,
                "--timeout",
                "20",
                "--track-csv",
                str(track),
            ]
        )
        wall = time.monotonic() - t0
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert fake.takeoff_alts == [3.0]
    sps = fake.setpoints
    assert all(s.coordinate_frame == M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT for s in sps)
    assert all(s.type_mask == 3544 for s in sps)
    stamps = [s.time_boot_ms for s in sps]
    assert stamps == sorted(stamps)
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    assert sum(g == 100 for g in gaps) >= 0.8 * len(gaps)  # 10 Hz of vehicle time
    # Target moves 2 m per vehicle second from the start altitude to 13 m.
    ramp = [s for s in sps if s.alt < 12.9]
    assert len(ramp) >= 30
    for a, b in zip(ramp, ramp[1:]):
        assert (b.alt - a.alt) == pytest.approx(2.0 * (b.time_boot_ms - a.time_boot_ms) / 1000, abs=1e-3)
    assert sps[-1].alt == pytest.approx(13.0)
    assert ramp[1].vz == pytest.approx(-2.0)  # NED: climbing is negative
    assert sps[-1].vz == 0.0
    # 5 vehicle seconds of ramp took far less wall time at 8x.
    assert wall < 8
    lines = [line for line in captured.out.splitlines() if line.startswith("t=")]
    assert len(lines) >= 5 and "target" in lines[0]
    assert lines[0].startswith("t=   0.0 s")
    stamps = [float(line[2:].split()[0]) for line in lines]
    # once per vehicle second, to the granularity of the position messages (the fake runs on wall time)
    assert all(0.85 <= b - a <= 1.6 for a, b in zip(stamps, stamps[1:])), stamps  # printed to 0.1 s
    rows = load_track_csv(track)
    assert rows[-1]["relative_alt_m"] == pytest.approx(13.0, abs=0.5)


def test_monitor_count_lines(capsys):
    with FakeVehicle(greeting="Hello from fake") as fake:
        t0 = time.monotonic()
        rc = cli.main(["monitor", "--count", "3", "--connect", fake.url])
        wall = time.monotonic() - t0
    assert rc == 0
    lines = capsys.readouterr().out.splitlines()
    assert "STATUSTEXT NOTICE: Hello from fake" in lines
    status = [l for l in lines if not l.startswith("STATUSTEXT")]
    assert len(status) == 3
    assert 1.8 < wall < 5  # one line per wall second
    assert status[-1].startswith("STABILIZE DISARMED alt 0.0m gs 1.5m/s hdg 90 gps 3D/10sats batt 12.60V 87%")


def test_altitude_ramp_descent_in_local_frame(capsys):
    with FakeVehicle(speedup=8.0, climb_rate=6.0) as fake:
        args = ["--connect", fake.url, "--timeout", "20", "--hold", "0.5"]
        assert cli.main(["altitude-ramp", "--to", "6", "--rate", "3", *args]) == 0
        assert cli.main(["altitude-ramp", "--to", "2", "--rate", "1", "--frame", "local", *args]) == 0
        final_alt = fake.alt
    assert fake.takeoff_alts == [3.0]  # the second ramp started in the air: no takeoff
    kinds = [s.get_type() for s in fake.setpoints]
    first_local = kinds.index("SET_POSITION_TARGET_LOCAL_NED")
    assert set(kinds[:first_local]) == {"SET_POSITION_TARGET_GLOBAL_INT"}
    local = fake.setpoints[first_local:]
    assert all(kind == "SET_POSITION_TARGET_LOCAL_NED" for kind in kinds[first_local:])
    assert all(s.coordinate_frame == M.MAV_FRAME_LOCAL_NED and s.type_mask == 3544 for s in local)
    assert all((s.x, s.y) == (1.0, 2.0) for s in local)  # x/y held where the ramp began
    downs = [-s.z for s in local]
    assert downs == sorted(downs, reverse=True)
    assert downs[-1] == pytest.approx(2.0, abs=0.05)
    assert local[1].vz == pytest.approx(1.0)  # NED: descending is positive
    assert final_alt == pytest.approx(2.0, abs=0.5)
    out = capsys.readouterr().out
    assert "ramp 6.00 m -> 2.00 m at 1 m/s (4.0 vehicle s)" in out


def test_monitor_timeout_without_count_is_a_duration(capsys):
    with FakeVehicle() as fake:
        t0 = time.monotonic()
        rc = cli.main(["monitor", "--timeout", "2.5", "--connect", fake.url])
        wall = time.monotonic() - t0
    assert rc == 0
    assert 2.2 < wall < 4
    lines = capsys.readouterr().out.splitlines()
    assert 2 <= len(lines) <= 3 and all(" DISARMED " in line for line in lines)
