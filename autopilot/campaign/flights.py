"""Flights a campaign flies through the vehicle's MAVLink services, in process and in simulated
time: a GCS speaking pymavlink's codec over a MemoryTransport, as the test harness does, so the
mission, command and parameter services are the ones a ground station meets over UDP.

- `fly_mission`: a QGC WPL file flown as `gcs_tools fly-mission` flies it (upload, arm when
  ready in the guided mode, take off a multirotor, AUTO + MISSION_START, until landed and
  disarmed or, for an airship or plane, the mission is complete).
- `dora_hover`: DORA's seed study on the vehicle: LOITER, arm, take off to 10 m, then the seed's
  wind (SIM_SEED_WIND 1) for the run; the wander diameter as the study measures it.

Every protocol timeout runs on the simulated clock, so a flight is a pure function of its case."""

from __future__ import annotations

import math
import os

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mav2  # noqa: E402

from autopilot.campaign import mission_end as me  # noqa: E402
from autopilot.mavlink.transport import MemoryTransport  # noqa: E402
from autopilot.sitl.pacer import SimClock  # noqa: E402
from autopilot.sitl.runner import attach_mavlink  # noqa: E402
from autopilot.sitl.vehicles import study_module, vehicle_class  # noqa: E402

TRACK_HZ = 10
COPTER_TYPES = (mav2.MAV_TYPE_QUADROTOR, mav2.MAV_TYPE_HEXAROTOR, mav2.MAV_TYPE_OCTOROTOR, mav2.MAV_TYPE_TRICOPTER)
NAV_POSITION_CMDS = (
    mav2.MAV_CMD_NAV_WAYPOINT,
    mav2.MAV_CMD_NAV_LOITER_TIME,
    mav2.MAV_CMD_NAV_LOITER_UNLIM,
    mav2.MAV_CMD_NAV_LOITER_TURNS,
    mav2.MAV_CMD_NAV_LAND,
)
CRASH_TILT_DEG = 75.0


class FlightError(RuntimeError):
    """The vehicle refused a step of the flight or never got there (a failed row)."""


class _Sink:
    def __init__(self) -> None:
        self.data: list[bytes] = []

    def write(self, b: bytes) -> None:
        self.data.append(bytes(b))


class InProcessGcs:
    """A ground station on the vehicle's MemoryTransport; `step(s)` runs the vehicle."""

    def __init__(self, vehicle) -> None:
        self.v = vehicle
        self.t = MemoryTransport("campaign")
        self.server = attach_mavlink(vehicle, [self.t], SimClock(vehicle))
        self._sink = _Sink()
        self.mav = mav2.MAVLink(self._sink, srcSystem=255, srcComponent=190)
        self.parser = mav2.MAVLink(None)
        self.parser.robust_parsing = True
        self.inbox: list = []
        self.heartbeat = None

    def send(self, msg) -> None:
        self.mav.send(msg)
        for b in self._sink.data:
            self.t.inject(b)
        self._sink.data.clear()

    def pump(self) -> list:
        sent, self.t.sent = self.t.sent, []
        out = []
        for b in sent:
            for msg in self.parser.parse_buffer(b) or []:
                if msg.get_type() == "BAD_DATA":
                    continue
                if msg.get_type() == "HEARTBEAT" and msg.get_srcComponent() == 1:
                    self.heartbeat = msg
                out.append(msg)
        self.inbox.extend(out)
        return out

    def step(self, seconds: float) -> list:
        self.v.run_for(seconds)
        return self.pump()

    def take(self, mtype: str) -> list:
        got = [m for m in self.inbox if m.get_type() == mtype]
        self.inbox = [m for m in self.inbox if m.get_type() != mtype]
        return got

    @property
    def armed(self) -> bool:
        return bool(self.heartbeat and self.heartbeat.base_mode & mav2.MAV_MODE_FLAG_SAFETY_ARMED)

    def mode_number(self, name: str) -> int:
        table = mavutil.mode_mapping_byname(self.heartbeat.type)
        if not table or name not in table:
            raise FlightError(f"the vehicle's type has no {name} mode")
        return table[name]

    def command(self, cmd: int, *params: float, wait_s: float = 1.0) -> int:
        """COMMAND_LONG; returns the COMMAND_ACK result (FlightError on no answer)."""
        p = list(params) + [0.0] * (7 - len(params))
        self.take("COMMAND_ACK")
        self.send(mav2.MAVLink_command_long_message(1, 1, cmd, 0, *p))
        end = self.v.time_s + wait_s
        while self.v.time_s < end:
            self.step(0.02)
            for a in self.take("COMMAND_ACK"):
                if a.command == cmd:
                    return a.result
        raise FlightError(f"no COMMAND_ACK for command {cmd}")

    def set_mode(self, name: str) -> int:
        return self.command(mav2.MAV_CMD_DO_SET_MODE, mav2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, self.mode_number(name))

    def param_set(self, name: str, value: float) -> None:
        self.take("PARAM_VALUE")
        self.send(mav2.MAVLink_param_set_message(1, 1, name.encode(), float(value), mav2.MAV_PARAM_TYPE_REAL32))
        for _ in range(50):
            self.step(0.02)
            for pv in self.take("PARAM_VALUE"):
                if pv.param_id == name:
                    if abs(pv.param_value - value) > 1e-6 * max(1.0, abs(value)):
                        raise FlightError(f"PARAM_SET {name} {value:g} refused (kept {pv.param_value:g})")
                    return
        raise FlightError(f"no PARAM_VALUE for {name}")

    def wait_heartbeat(self) -> None:
        for _ in range(300):
            if self.heartbeat is not None:
                return
            self.step(0.01)
        raise FlightError("no HEARTBEAT from the vehicle")

    def arm_when_ready(self, mode: str, timeout_s: float = 120.0) -> int:
        """Set `mode` and arm, once a second until accepted, as gcs_tools' arm_when_ready."""
        end = self.v.time_s + timeout_s
        attempts = 0
        while self.v.time_s < end:
            attempts += 1
            if (
                self.set_mode(mode) == mav2.MAV_RESULT_ACCEPTED
                and self.command(mav2.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav2.MAV_RESULT_ACCEPTED
            ):
                self.step(1.0)
                if self.armed:
                    return attempts
            self.step(1.0)
        raise FlightError(f"the vehicle never became ready to arm in {timeout_s:g} s")

    def upload(self, items: list, timeout_s: float = 30.0) -> None:
        """The mission protocol: MISSION_COUNT, answer each MISSION_REQUEST(_INT), MISSION_ACK."""
        self.take("MISSION_ACK")
        self.send(mav2.MAVLink_mission_count_message(1, 1, len(items), 0))
        end = self.v.time_s + timeout_s
        while self.v.time_s < end:
            self.step(0.02)
            for req in self.take("MISSION_REQUEST_INT") + self.take("MISSION_REQUEST"):
                if 0 <= req.seq < len(items):
                    self.send(items[req.seq])
            for ack in self.take("MISSION_ACK"):
                if ack.type != mav2.MAV_MISSION_ACCEPTED:
                    raise FlightError(f"mission refused: MISSION_ACK type {ack.type}")
                return
        raise FlightError("mission upload: no MISSION_ACK")


def read_mission(path: str) -> list:
    """The items of a QGC WPL 110 file (the shared formats reader); ValueError if it is not one."""
    from formats.wpl import load_wpl

    items = load_wpl(path)
    if len(items) < 2:
        raise ValueError("a mission needs home (item 0) and at least one item")
    return items


def _mission_items(wpl: list) -> list:
    from dataclasses import replace

    from formats.wpl import int_fields

    return [
        mav2.MAVLink_mission_item_int_message(1, 1, **int_fields(replace(w, current=0)), mission_type=0) for w in wpl
    ]


def _track_task(v, rows: list, current: list):
    def task(now_us: int) -> None:
        n, e, up, roll, pitch, _yaw = v.truth_pose()[:6]
        rows.append((now_us * 1e-6, n, e, up, roll, pitch, current[0]))

    return task


def _vehicle(plant: str, params: dict, seed: int):
    return vehicle_class(plant)(seed=seed, extra_params=params)


def _cross_track(rows, a, b, seq) -> list[float]:
    """|distance| from the leg a -> b of the track points flown towards item `seq`, over the
    middle 80 % of the leg (the turns at its ends are not cross-track error)."""
    dn, de = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dn, de)
    if length < 1.0:
        return []
    out = []
    for r in rows:
        if r[6] != seq:
            continue
        pn, pe = r[1] - a[0], r[2] - a[1]
        along = (pn * dn + pe * de) / length
        if 0.1 * length <= along <= 0.9 * length:
            out.append(abs(pn * de - pe * dn) / length)
    return out


def fly_mission(plant: str, params: dict, seed: int, path: str, limits: dict | None = None) -> dict:
    """Fly a QGC WPL mission on `plant`; metrics: items reached of total, success, mission time,
    closest approach to each position item (truth), cross-track max and RMS on the legs between
    waypoints, largest altitude, crashed (tilt beyond CRASH_TILT_DEG). A flight past its time
    limit or without progress (mission_end.py; `limits` may set time_limit_s, no_progress_s)
    raises FlightEnded with the reason and these metrics."""
    wpl = read_mission(path)
    items = _mission_items(wpl)
    v = _vehicle(plant, params, seed)
    limits = limits or {}
    speed = v.stack.params.get("WPNAV_SPEED")
    limit_s = limits.get("time_limit_s") or me.time_limit_s(wpl, speed / 100.0 if speed else None)
    watch = me.ProgressWatch(wpl, limits.get("no_progress_s") or me.NO_PROGRESS_S)
    g = InProcessGcs(v)
    g.wait_heartbeat()
    copter = g.heartbeat.type in COPTER_TYPES
    g.upload(items)
    guided = "GUIDED" if copter else ("LOITER" if g.heartbeat.type == mav2.MAV_TYPE_AIRSHIP else None)
    if guided:
        g.arm_when_ready(guided)
    else:  # a plane: armed where it is, in its current mode
        g.arm_when_ready(mavutil.mode_string_v10(g.heartbeat))
    rows: list = []
    current = [-1]
    v.add_task("campaign-track", TRACK_HZ, _track_task(v, rows, current))
    if copter:
        alt = next((w.alt_m for w in wpl if w.command == mav2.MAV_CMD_NAV_TAKEOFF and w.alt_m > 0), 10.0)
        if g.command(mav2.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, alt) != mav2.MAV_RESULT_ACCEPTED:
            raise FlightError("takeoff refused")
        if not v.run_until(lambda: v.truth_pose()[2] >= 0.9 * alt, 60.0):
            raise FlightError(f"never reached {0.9 * alt:.1f} m after takeoff")
        g.pump()
    if g.set_mode("AUTO") != mav2.MAV_RESULT_ACCEPTED:
        raise FlightError("AUTO refused")
    if g.command(mav2.MAV_CMD_MISSION_START, 0, 0) != mav2.MAV_RESULT_ACCEPTED:
        raise FlightError("MISSION_START refused")
    t0 = v.time_s
    reached: set[int] = set()
    last = len(items) - 1
    complete = False
    ended = None
    while ended is None:
        if v.time_s - t0 >= limit_s:
            ended = f"mission time limit {limit_s:.0f} s reached at item {current[0]}"
            break
        g.step(0.1)
        for mc in g.take("MISSION_CURRENT"):
            current[0] = mc.seq
            if getattr(mc, "mission_state", 0) == mav2.MISSION_STATE_COMPLETE:
                complete = True
        reached |= {r.seq for r in g.take("MISSION_ITEM_REACHED")}
        if copter and not g.armed:
            complete = True
            break
        if not copter and (complete or last in reached or not g.armed):
            complete = True
            break
        n, e, up = v.truth_pose()[:3]
        ended = watch.update(current[0], (n, e, up), v.time_s)
    g.inbox.clear()
    m = _mission_metrics(v, wpl, rows, reached, t0, complete)
    if ended:
        raise me.FlightEnded(ended, m)
    return m


def _mission_metrics(v, wpl: list, rows: list, reached: set, t0: float, complete: bool) -> dict:
    from autopilot.frames import geodetic_to_ne

    last = len(wpl) - 1
    home = v.home
    m = {
        "items_total": float(last),
        "items_reached": float(len(reached & set(range(1, last + 1)))),
        "mission_time_s": v.time_s - t0,
    }
    m["success"] = float(complete and m["items_reached"] == last)
    flight = [r for r in rows if r[0] >= t0]
    prev = None
    xt: list[float] = []
    for w in wpl[1:]:
        if w.command not in NAV_POSITION_CMDS or not w.has_position:
            continue
        ne = geodetic_to_ne(home[0], home[1], w.lat_deg, w.lon_deg)
        m[f"wp{w.seq}_closest_m"] = min((math.hypot(r[1] - ne[0], r[2] - ne[1]) for r in flight), default=math.nan)
        if prev is not None and w.command == mav2.MAV_CMD_NAV_WAYPOINT:
            xt += _cross_track(flight, prev, ne, w.seq)
        prev = ne
    m["xtrack_max_m"] = max(xt) if xt else math.nan
    m["xtrack_rms_m"] = math.sqrt(sum(x * x for x in xt) / len(xt)) if xt else math.nan
    m["alt_max_m"] = max((r[3] for r in rows), default=math.nan)
    tilt = max((max(abs(r[4]), abs(r[5])) for r in rows), default=0.0)
    m["crashed"] = float(math.degrees(tilt) > CRASH_TILT_DEG)
    return m


def dora_hover(plant: str, params: dict, seed: int, seconds: float, seed_wind: bool = True) -> dict:
    """DORA's hover (seed 001 §6) on the vehicle, commanded over MAVLink: LOITER, arm, take off
    to 10 m, then `seconds` of the seed's wind. Metrics as the study's: the track's diameter
    over the whole hover and after SETTLED_S, the largest distance from where the hover began,
    the largest altitude error."""
    study = study_module(plant)
    v = _vehicle(plant, params, seed)
    g = InProcessGcs(v)
    g.wait_heartbeat()
    g.arm_when_ready("LOITER")
    if g.command(mav2.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0) != mav2.MAV_RESULT_ACCEPTED:
        raise FlightError("takeoff refused")
    if not v.run_until(lambda: v.truth_pose()[2] >= 9.5, 120.0):
        raise FlightError("never reached 9.5 m")
    if seed_wind:
        g.param_set("SIM_SEED_WIND", 1)
    rows: list = []
    v.add_task("campaign-track", TRACK_HZ, _track_task(v, rows, [0]))
    t0 = v.time_s
    end = t0 + seconds
    while v.time_s < end - 1e-9:
        g.step(min(1.0, end - v.time_s))
        g.inbox.clear()
    n0, e0 = rows[0][1], rows[0][2]
    xs = [r[1] for r in rows]
    ys = [r[2] for r in rows]
    late = [(r[1], r[2]) for r in rows if r[0] - t0 >= study.SETTLED_S]
    return {
        "diameter_m": study.track_diameter(xs, ys),
        "settled_diameter_m": study.track_diameter([p[0] for p in late], [p[1] for p in late])
        if len(late) > 1
        else math.nan,
        "max_dist_m": max(math.hypot(r[1] - n0, r[2] - e0) for r in rows),
        "h_err_max_m": max(abs(r[3] - 10.0) for r in rows),
    }
