"""The fence and the rally points of one vehicle, and what the vehicle does with them.

`Geofencing` is composed into a FlightStack (it needs only the stack's estimate, home, arming
and mode-role API): it stores the uploaded fence (mission type 1) and rally points (type 2),
adds the fence pre-arm check, checks the fence at 25 Hz as ArduCopter does (also disarmed, so
that the pre-arm check and FENCE_STATUS are current) and, armed, answers a fresh breach with
FENCE_ACTION (autopilot.geofence.breach_response: the first of the listed modes this vehicle
has; "Fence: no RTL or LAND mode on this vehicle" otherwise). `return_target` is where RTL goes
(autopilot.rally). The MAVLink mission service reaches both stores through `fence_items`,
`set_fence_items`, `rally_items` and `set_rally_items`.
"""

from __future__ import annotations

from collections.abc import Sequence

from autopilot import geofence as gf
from autopilot import mission as mi
from autopilot import rally as ry
from autopilot.frames import geodetic_to_ne
from autopilot.params import ParamSpec

NOTICE, WARNING, INFO = 5, 4, 6
FENCE_RALLY_PARAMS: list[ParamSpec] = [*gf.FENCE_PARAMS, *ry.RALLY_PARAMS]


class Geofencing:
    """Fence + rally for one FlightStack `stack` (whose params include FENCE_RALLY_PARAMS)."""

    def __init__(self, stack) -> None:
        self.stack = stack
        self.params = stack.params
        self.fence = gf.Fence(self.params)
        self.fence_items: list[mi.MissionItem] = []
        self.rally_items: list[mi.MissionItem] = []
        self._next_check_us = 0
        self.last_breach_us: int | None = None
        self.last_response: tuple[str, ...] = ()

    # -- stores ---------------------------------------------------------------------------------
    def set_fence_items(self, items: Sequence[mi.MissionItem]) -> str:
        """Replace the fence (MissionItemError if it is not a valid fence: then nothing changes)."""
        zones = gf.parse_fence(list(items))
        self.fence_items = [it.with_seq(k) for k, it in enumerate(items)]
        self.fence.set_zones(zones)
        self.params.set("FENCE_TOTAL", len(self.fence_items), save=False)
        return f"Fence: {len(zones.polygons)} polygons, {len(zones.circles)} circles received"

    def set_rally_items(self, items: Sequence[mi.MissionItem]) -> str:
        for it in items:
            ry.validate_rally_item(it)
        self.rally_items = [it.with_seq(k) for k, it in enumerate(items)]
        self.params.set("RALLY_TOTAL", len(self.rally_items), save=False)
        return f"Rally: {len(self.rally_items)} points received"

    # -- positions --------------------------------------------------------------------------------
    def _position(self) -> gf.Position | None:
        s = self.stack
        o = s.est.origin
        if o is None or not s.est.position_ok:
            return None
        self.fence.bind((o[0], o[1]))
        n, e, _d = s.est.pos_ned_m
        hn, he, _hd = s.home_ned()
        return gf.Position((n, e), (hn, he), s.alt_above_home_m())

    def rally_points_ne(self) -> list[tuple[float, float, float]]:
        """Rally points as (north, east, altitude above home) from the stack's origin."""
        s = self.stack
        o = s.est.origin
        if o is None:
            return []
        home_alt = s.home[2] if s.home else o[2]
        out = []
        for it in self.rally_items:
            n, e = geodetic_to_ne(o[0], o[1], it.lat_deg, it.lon_deg)
            alt = it.alt_m - home_alt if it.frame in mi.ABSOLUTE_FRAMES else it.alt_m
            out.append((n, e, alt))
        return out

    def return_target(self) -> ry.ReturnTarget:
        """The RTL destination now: the nearest valid rally point, or home (AP_Rally)."""
        s = self.stack
        pos = self._position()
        hn, he, _ = s.home_ned()
        if pos is None:
            return ry.ReturnTarget((hn, he), None, None)

        def inside_fence(p: tuple[float, float, float]) -> bool:
            return self.fence.destination_ok(gf.Position((p[0], p[1]), (hn, he), p[2]))

        return ry.best_return(
            pos.ne_m,
            (hn, he),
            self.rally_points_ne(),
            self.params["RALLY_LIMIT_KM"],
            bool(self.params["RALLY_INCL_HOME"]),
            inside_fence,
        )

    def fence_return_ne(self) -> tuple[float, float]:
        """The fence return point (MAV_CMD_NAV_FENCE_RETURN_POINT) as NE, or home without one."""
        s = self.stack
        o = s.est.origin
        rp = self.fence.zones.return_point
        if rp is not None and o is not None:
            return geodetic_to_ne(o[0], o[1], rp[0], rp[1])
        hn, he, _ = s.home_ned()
        return (hn, he)

    # -- checks -------------------------------------------------------------------------------------
    def prearm_failure(self) -> str | None:
        return self.fence.prearm_failure(self._position())

    def enable(self, p1: int) -> str:
        """MAV_CMD_DO_FENCE_ENABLE: 1 enable, 0 disable, 2 disable the floor only; returns the text."""
        if p1 == 2:
            self.fence.enable(False, gf.ALT_MIN)
            return "Fence floor disabled"
        self.fence.enable(bool(p1), gf.ALL_FENCES if p1 == 0 else gf.ARMING_FENCES)
        return "Fence enabled" if p1 else "Fence disabled"

    def update(self, now_us: int, landing_or_landed: bool) -> None:
        """Call every control tick; checks at 25 Hz and takes the breach action."""
        if now_us < self._next_check_us:
            return
        self._next_check_us = now_us + gf.CHECK_PERIOD_US
        pos = self._position()
        if pos is None:
            return
        s = self.stack
        new = self.fence.check(pos, now_us // 1000, landing_or_landed or not s.armed)
        for text in self.fence.take_messages():
            if s.armed and not s.landed:
                s.say(NOTICE, text)
        if not new or not s.armed:
            return
        self.last_breach_us = now_us
        s.request_message("FENCE_STATUS")  # at once, as AC_Fence::record_breach
        alt_max = bool(self.fence.breaches & gf.ALT_MAX)
        respond = getattr(s, "FENCE_RESPONSE", gf.breach_response)  # ArduCopter's unless the vehicle's
        response = respond(
            int(self.params["FENCE_ACTION"]), self.fence.breach_distance(new), s.landed, alt_max_breached=alt_max
        )
        self.last_response = response
        for name in response:
            if name == "DISARM":
                s.disarm(force=True, reason="fence breach")
                return
            if s.role(name) is None:
                continue
            if s.mode.number == s.role(name):
                return
            res, _text = s.set_role(name)
            if res == 0:
                if name == "GUIDED" and hasattr(s, "guided_target"):
                    s.guided_target = self.fence_return_ne()  # ArduPlane: guided to the return point
                return
        if response:
            s.say(WARNING, f"Fence: no {' or '.join(response)} mode on the {s.VEHICLE_NAME}")
