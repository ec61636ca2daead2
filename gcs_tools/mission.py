"""Mission upload/download over the MAVLink mission protocol (mission_type 0)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from formats.numbers import shortest_float32
from formats.wpl import MissionItem, check_sequence
from gcs_tools.connect import Message, VehicleLink, enum_name, mavlink
from gcs_tools.errors import MissionError, MissionRejectedError

MISSION_TYPE = mavlink.MAV_MISSION_TYPE_MISSION

# Float-position frames in files -> the *_INT frames MISSION_ITEM_INT uses.
FILE_TO_INT_FRAME = {
    mavlink.MAV_FRAME_GLOBAL: mavlink.MAV_FRAME_GLOBAL_INT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT: mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT: mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
}
INT_TO_FILE_FRAME = {v: k for k, v in FILE_TO_INT_FRAME.items()}

Progress = Callable[[int, int], None] | None


def _degrees_to_e7(value: float) -> int:
    return int(round(value * 1e7))


def item_int_fields(item: MissionItem) -> dict:
    """Keyword arguments for ``mission_item_int_send`` (without target ids)."""
    return dict(
        seq=item.seq,
        frame=FILE_TO_INT_FRAME.get(item.frame, item.frame),
        command=item.command,
        current=item.current,
        autocontinue=item.autocontinue,
        param1=item.param1,
        param2=item.param2,
        param3=item.param3,
        param4=item.param4,
        x=_degrees_to_e7(item.x),
        y=_degrees_to_e7(item.y),
        z=item.z,
        mission_type=MISSION_TYPE,
    )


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
        x=x,
        y=y,
        z=shortest_float32(msg.z),
        autocontinue=msg.autocontinue,
    )


def _ours(link: VehicleLink) -> Callable[[Message], bool]:
    def check(msg: Message) -> bool:
        return getattr(msg, "mission_type", MISSION_TYPE) == MISSION_TYPE and link.addressed_to_us(msg)

    return check


def _rejected(msg: Message, action: str) -> MissionRejectedError:
    name = enum_name("MAV_MISSION_RESULT", msg.type)
    return MissionRejectedError(msg.type, name, f"mission {action} rejected by vehicle: {name}")


def upload_mission(
    link: VehicleLink,
    items: Sequence[MissionItem],
    *,
    timeout: float = 30.0,
    request_timeout: float = 1.5,
    count_tries: int = 3,
    progress: Progress = None,
) -> None:
    """Upload ``items`` (item 0 = home); returns when the vehicle ACKs ACCEPTED.

    MISSION_COUNT is re-sent if no MISSION_REQUEST(_INT) arrives within
    ``request_timeout`` (``count_tries`` tries). Raises MissionRejectedError on
    a non-ACCEPTED ack, MissionError on silence or protocol errors.
    ``progress(seq, count)`` is called for every item sent.
    """
    items = list(items)
    check_sequence(items)
    count = len(items)
    ours = _ours(link)
    types = ("MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ACK")
    link.drain()
    link.mav.mission_count_send(
        link.target_system, link.target_component, count, MISSION_TYPE
    )
    tries = 1
    started = time.monotonic()
    last_activity = started
    stall_limit = max(5.0, 3 * request_timeout)
    sent: set[int] = set()
    while True:
        msg = link.recv(types, timeout=request_timeout, condition=ours)
        now = time.monotonic()
        if msg is None:
            if not sent:
                if tries >= count_tries:
                    raise MissionError(
                        f"mission upload: no MISSION_REQUEST after sending MISSION_COUNT "
                        f"{tries} times"
                    )
                tries += 1
                link.mav.mission_count_send(
                    link.target_system, link.target_component, count, MISSION_TYPE
                )
            elif now - last_activity > stall_limit:
                raise MissionError(
                    f"mission upload stalled: no request for {now - last_activity:.1f} s "
                    f"after {len(sent)}/{count} items"
                )
        elif msg.get_type() == "MISSION_ACK":
            if msg.type != mavlink.MAV_MISSION_ACCEPTED:
                raise _rejected(msg, "upload")
            if count == 0 or len(sent) == count:
                return
            # An ACCEPTED ack before every item was requested is stale; ignore it.
        else:
            last_activity = now
            seq = msg.seq
            if not 0 <= seq < count:
                raise MissionError(
                    f"mission upload: vehicle requested item {seq} of a {count}-item mission"
                )
            link.mav.mission_item_int_send(
                link.target_system, link.target_component, **item_int_fields(items[seq])
            )
            if seq not in sent:
                sent.add(seq)
                if progress:
                    progress(seq, count)
        if now - started > timeout:
            raise MissionError(f"mission upload did not finish within {timeout:g} s")


def download_mission(
    link: VehicleLink,
    *,
    timeout: float = 30.0,
    item_timeout: float = 1.0,
    tries: int = 5,
    progress: Progress = None,
) -> list[MissionItem]:
    """Download the vehicle's mission (item 0 = home) and ACK it.

    Each MISSION_REQUEST_LIST / MISSION_REQUEST_INT is retried after
    ``item_timeout`` wall seconds without an answer, up to ``tries`` times.
    """
    ours = _ours(link)
    started = time.monotonic()

    def refusal_or(seq: int | None) -> Callable[[Message], bool]:
        # A non-ACCEPTED ack aborts; an ACCEPTED one is stale and ignored.
        def check(m: Message) -> bool:
            if not ours(m):
                return False
            if m.get_type() == "MISSION_ACK":
                return m.type != mavlink.MAV_MISSION_ACCEPTED
            return seq is None or m.seq == seq

        return check

    def check_time() -> None:
        if time.monotonic() - started > timeout:
            raise MissionError(f"mission download did not finish within {timeout:g} s")

    link.drain()
    count_msg = None
    for _ in range(max(1, tries)):
        link.mav.mission_request_list_send(
            link.target_system, link.target_component, MISSION_TYPE
        )
        count_msg = link.recv(
            ("MISSION_COUNT", "MISSION_ACK"), timeout=item_timeout, condition=refusal_or(None)
        )
        if count_msg is not None:
            break
        check_time()
    if count_msg is None:
        raise MissionError(f"mission download: no MISSION_COUNT after {tries} requests")
    if count_msg.get_type() == "MISSION_ACK":
        raise _rejected(count_msg, "download")
    count = count_msg.count

    items: list[MissionItem] = []
    for seq in range(count):
        msg = None
        for _ in range(max(1, tries)):
            link.mav.mission_request_int_send(
                link.target_system, link.target_component, seq, MISSION_TYPE
            )
            msg = link.recv(
                ("MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK"),
                timeout=item_timeout,
                condition=refusal_or(seq),
            )
            if msg is not None:
                break
            check_time()
        if msg is None:
            raise MissionError(f"mission download: no answer for item {seq} after {tries} requests")
        if msg.get_type() == "MISSION_ACK":
            raise _rejected(msg, "download")
        items.append(item_from_message(msg))
        if progress:
            progress(seq, count)
        check_time()
    link.mav.mission_ack_send(
        link.target_system, link.target_component, mavlink.MAV_MISSION_ACCEPTED, MISSION_TYPE
    )
    return items


def clear_mission(link: VehicleLink, *, timeout: float = 1.0, tries: int = 3) -> None:
    """MISSION_CLEAR_ALL; returns on an ACCEPTED MISSION_ACK."""
    ours = _ours(link)
    link.drain()
    for _ in range(max(1, tries)):
        link.mav.mission_clear_all_send(link.target_system, link.target_component, MISSION_TYPE)
        ack = link.recv("MISSION_ACK", timeout=timeout, condition=ours)
        if ack is None:
            continue
        if ack.type != mavlink.MAV_MISSION_ACCEPTED:
            raise _rejected(ack, "clear")
        return
    raise MissionError(f"mission clear: no MISSION_ACK after {tries} tries")
