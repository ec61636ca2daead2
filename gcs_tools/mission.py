"""Mission upload/download over the MAVLink mission protocol: the flight plan (mission_type
0), the geofence (1) and the rally points (2), and a whole QGroundControl .plan (all three)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from formats.numbers import shortest_float32
from formats.wpl import FILE_TO_INT_FRAME, MissionItem, check_sequence, int_fields
from gcs_tools.connect import Message, VehicleLink, enum_name, mavlink
from gcs_tools.errors import MissionError, MissionRejectedError, MissionTimeoutError

MISSION_TYPE = mavlink.MAV_MISSION_TYPE_MISSION

INT_TO_FILE_FRAME = {v: k for k, v in FILE_TO_INT_FRAME.items()}

Progress = Callable[[int, int], None] | None


def item_int_fields(item: MissionItem, mission_type: int = MISSION_TYPE) -> dict:
    """Keyword arguments for ``mission_item_int_send`` (without target ids)."""
    return dict(int_fields(item), mission_type=mission_type)


def item_from_message(msg: Message) -> MissionItem:
    """MissionItem from a MISSION_ITEM_INT (or legacy MISSION_ITEM), file frames."""
    if msg.get_type() == "MISSION_ITEM_INT":
        x, y = msg.x / 1e7, msg.y / 1e7
        frame = INT_TO_FILE_FRAME.get(msg.frame, msg.frame)
    else:
        x, y = shortest_float32(msg.x), shortest_float32(msg.y)
        frame = msg.frame
    return MissionItem(
        seq=msg.seq,
        current=msg.current,
        frame=frame,
        command=msg.command,
        param1=shortest_float32(msg.param1),
        param2=shortest_float32(msg.param2),
        param3=shortest_float32(msg.param3),
        param4=shortest_float32(msg.param4),
        lat_deg=x,
        lon_deg=y,
        alt_m=shortest_float32(msg.z),
        autocontinue=msg.autocontinue,
    )


def _ours(link: VehicleLink, mission_type: int = MISSION_TYPE) -> Callable[[Message], bool]:
    def check(msg: Message) -> bool:
        return getattr(msg, "mission_type", MISSION_TYPE) == mission_type and link.addressed_to_us(msg)

    return check


def _rejected(msg: Message, action: str) -> MissionRejectedError:
    name = enum_name("MAV_MISSION_RESULT", msg.type)
    return MissionRejectedError(msg.type, name, f"mission {action} rejected by vehicle: {name}")


UPLOAD_RESTARTS = 3  # MISSION_COUNT sent again after the vehicle cancelled the upload
VEHICLE_CANCEL_S = 8.0  # ArduPilot ends an upload after 8 s of its time without an item


def upload_mission(
    link: VehicleLink,
    items: Sequence[MissionItem],
    *,
    timeout: float = 60.0,
    request_timeout: float = 0.4,
    count_tries: int | None = None,
    progress: Progress = None,
    mission_type: int = MISSION_TYPE,
) -> None:
    """Upload ``items`` (item 0 = home); returns when the vehicle ACKs ACCEPTED.

    The vehicle drives the transfer with MISSION_REQUEST(_INT); on silence this side
    resends what moves it on: MISSION_COUNT until the first request, else the last
    requested item (which also brings back a lost final ACK), waiting ``request_timeout``
    s and 1.5 times longer per retry (at most 2 s), in vehicle time (VehicleLink.backoff). Requests
    for items already passed
    (stale, duplicated or reordered) and MAV_MISSION_INVALID_SEQUENCE acks (ArduPilot's answer
    to an out-of-order item, which does not end the upload) are ignored. If the vehicle
    cancels (MAV_MISSION_OPERATION_CANCELLED, or no request for 8 s of vehicle time) the
    upload starts again, up to UPLOAD_RESTARTS times. Raises MissionRejectedError on another
    non-ACCEPTED ack, MissionError when ``timeout`` wall s (or ``count_tries`` MISSION_COUNTs
    without an answer) run out. ``progress(seq, count)`` is called for every new item sent.
    ``mission_type`` picks the list: MISSION_TYPE, FENCE_TYPE or RALLY_TYPE.
    """
    items = list(items)
    check_sequence(items)
    count = len(items)
    ours = _ours(link, mission_type)
    types = ("MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ACK")
    started = time.monotonic()
    restarts = 0
    counts_sent = 0
    expected: int | None = None  # the item the vehicle asked for last
    sent: set[int] = set()
    backoff = link.backoff(request_timeout, max(2.0, request_timeout))
    last_request = (started, link.vehicle_time_s())

    def send_count() -> None:
        nonlocal counts_sent
        if count_tries is not None and counts_sent >= count_tries:
            raise MissionError(f"mission upload: no MISSION_REQUEST after sending MISSION_COUNT {counts_sent} times")
        counts_sent += 1
        link.mav.mission_count_send(link.target_system, link.target_component, count, mission_type)

    def send_item(seq: int) -> None:
        link.mav.mission_item_int_send(
            link.target_system, link.target_component, **item_int_fields(items[seq], mission_type)
        )

    def restart(why: str) -> None:
        nonlocal restarts, expected, last_request
        if restarts >= UPLOAD_RESTARTS:
            raise MissionError(f"mission upload: {why}, {restarts} restarts used up ({len(sent)}/{count} items sent)")
        restarts += 1
        expected = None
        sent.clear()
        backoff.reset()
        last_request = (time.monotonic(), link.vehicle_time_s())
        send_count()

    def vehicle_gave_up() -> bool:
        wall0, veh0 = last_request
        veh = link.vehicle_time_s()
        if veh is not None and veh0 is not None:
            return veh - veh0 > VEHICLE_CANCEL_S + 1.0
        return time.monotonic() - wall0 > VEHICLE_CANCEL_S + 1.0

    link.drain()
    send_count()
    wait = backoff.next()
    while True:
        left = timeout - (time.monotonic() - started)
        if left <= 0:
            raise MissionTimeoutError(
                f"mission upload did not finish within {timeout:g} s "
                f"({len(sent)}/{count} items requested, {restarts} restarts)"
            )
        msg = link.recv(types, timeout=min(wait, left), condition=ours, through_stalls=True)
        if msg is None:
            if expected is None:
                send_count()
            elif vehicle_gave_up():
                restart("the vehicle stopped asking for items")
            else:
                send_item(expected)
            wait = backoff.next()
            continue
        if msg.get_type() == "MISSION_ACK":
            if msg.type == mavlink.MAV_MISSION_ACCEPTED:
                if expected == count - 1 and len(sent) == count:
                    return
                continue  # stale: an ack of an earlier transfer
            if msg.type == mavlink.MAV_MISSION_INVALID_SEQUENCE:
                continue
            if msg.type == mavlink.MAV_MISSION_OPERATION_CANCELLED:
                restart("the vehicle cancelled the upload")
                wait = backoff.next()
                continue
            raise _rejected(msg, "upload")
        seq = msg.seq
        if not 0 <= seq < count:
            raise MissionError(f"mission upload: vehicle requested item {seq} of a {count}-item mission")
        if expected is not None and seq < expected:
            continue  # stale or duplicated request
        expected = seq
        last_request = (time.monotonic(), link.vehicle_time_s())
        send_item(seq)
        backoff.reset()
        wait = backoff.next()
        if seq not in sent:
            sent.add(seq)
            if progress:
                progress(seq, count)


def download_mission(
    link: VehicleLink,
    *,
    timeout: float = 60.0,
    item_timeout: float = 0.4,
    tries: int | None = None,
    window: int = 8,
    progress: Progress = None,
    mission_type: int = MISSION_TYPE,
) -> list[MissionItem]:
    """Download the vehicle's mission (item 0 = home) and ACK it.

    MISSION_REQUEST_LIST is retried until MISSION_COUNT arrives; then the missing items
    are asked for ``window`` at a time (the vehicle answers any seq), each round waiting
    ``item_timeout`` s, 1.5 times longer after a round that brought nothing (at most
    2 s), in vehicle time (VehicleLink.backoff). Duplicated and stale items are ignored. Raises
    MissionRejectedError on a refusal,
    MissionError after ``timeout`` wall s or ``tries`` fruitless rounds in a row.
    ``mission_type`` picks the list: MISSION_TYPE, FENCE_TYPE or RALLY_TYPE.
    """
    ours = _ours(link, mission_type)
    started = time.monotonic()

    def refusal_or_item(m: Message) -> bool:
        # A non-ACCEPTED ack aborts; an ACCEPTED one is stale and ignored.
        if not ours(m):
            return False
        if m.get_type() == "MISSION_ACK":
            return m.type != mavlink.MAV_MISSION_ACCEPTED
        return True

    def left(what: str) -> float:
        remaining = timeout - (time.monotonic() - started)
        if remaining <= 0:
            raise MissionTimeoutError(f"mission download did not finish within {timeout:g} s ({what})")
        return remaining

    link.drain()
    backoff = link.backoff(item_timeout, max(2.0, item_timeout), tries)
    count_msg = None
    while count_msg is None:
        wait = backoff.next()
        if wait is None:
            raise MissionError(f"mission download: no MISSION_COUNT after {tries} requests")
        link.mav.mission_request_list_send(link.target_system, link.target_component, mission_type)
        count_msg = link.recv(
            ("MISSION_COUNT", "MISSION_ACK"),
            timeout=min(wait, left("no count")),
            condition=refusal_or_item,
            through_stalls=True,
        )
    if count_msg.get_type() == "MISSION_ACK":
        raise _rejected(count_msg, "download")
    count = count_msg.count

    got: dict[int, MissionItem] = {}
    backoff = link.backoff(item_timeout, max(2.0, item_timeout), tries)
    while len(got) < count:
        batch = [seq for seq in range(count) if seq not in got][: max(1, window)]
        wait = backoff.next()
        if wait is None:
            raise MissionError(f"mission download: no answer for item {batch[0]} after {tries} rounds")
        for seq in batch:
            link.mav.mission_request_int_send(link.target_system, link.target_component, seq, mission_type)
        end = time.monotonic() + min(wait, left(f"{len(got)}/{count} items"))
        new = 0
        while any(seq not in got for seq in batch):
            remaining = end - time.monotonic()
            if remaining <= 0:
                break
            msg = link.recv(
                ("MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK"),
                timeout=remaining,
                condition=refusal_or_item,
                through_stalls=True,
            )
            if msg is None:
                break
            if msg.get_type() == "MISSION_ACK":
                raise _rejected(msg, "download")
            if 0 <= msg.seq < count and msg.seq not in got:
                got[msg.seq] = item_from_message(msg)
                new += 1
                if progress:
                    progress(msg.seq, count)
        if new:
            backoff.reset()
    link.mav.mission_ack_send(link.target_system, link.target_component, mavlink.MAV_MISSION_ACCEPTED, mission_type)
    return [got[seq] for seq in range(count)]


def clear_mission(link: VehicleLink, *, timeout: float = 0.4, tries: int = 8, mission_type: int = MISSION_TYPE) -> None:
    """MISSION_CLEAR_ALL, retried with back-off; returns on an ACCEPTED MISSION_ACK."""
    ours = _ours(link, mission_type)
    link.drain()
    backoff = link.backoff(timeout, max(2.0, timeout), tries)
    for _ in range(max(1, tries)):
        link.mav.mission_clear_all_send(link.target_system, link.target_component, mission_type)
        ack = link.recv("MISSION_ACK", timeout=backoff.next(), condition=ours, through_stalls=True)
        if ack is None:
            continue
        if ack.type != mavlink.MAV_MISSION_ACCEPTED:
            raise _rejected(ack, "clear")
        return
    raise MissionError(f"mission clear: no MISSION_ACK after {tries} tries")


FENCE_TYPE = mavlink.MAV_MISSION_TYPE_FENCE
RALLY_TYPE = mavlink.MAV_MISSION_TYPE_RALLY


def upload_plan(link: VehicleLink, plan, *, timeout: float = 30.0) -> None:
    """Upload a formats.plan.Plan as QGroundControl does: mission, then fence, then rally
    (an empty fence or rally list clears that type on the vehicle)."""
    started = time.monotonic()

    def left() -> float:
        return max(1.0, timeout - (time.monotonic() - started))

    upload_mission(link, plan.mission, timeout=left())
    upload_mission(link, plan.fence, timeout=left(), mission_type=FENCE_TYPE)
    upload_mission(link, plan.rally, timeout=left(), mission_type=RALLY_TYPE)


def download_plan(link: VehicleLink, *, timeout: float = 30.0):
    """The vehicle's mission, fence and rally points as a formats.plan.Plan."""
    from formats.plan import Plan

    started = time.monotonic()

    def left() -> float:
        return max(1.0, timeout - (time.monotonic() - started))

    mission = download_mission(link, timeout=left())
    fence = download_mission(link, timeout=left(), mission_type=FENCE_TYPE)
    rally = download_mission(link, timeout=left(), mission_type=RALLY_TYPE)
    return Plan(mission, fence, rally)
