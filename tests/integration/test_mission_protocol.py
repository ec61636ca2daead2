"""The vehicle's side of the mission upload protocol off the happy path, in simulated time:
re-requests after 1 s, cancel after 8 s, duplicates and items from the future, restart and
clear by the uploading GCS, a second GCS refused, the lost final ack, random-access download.
The pacer's wall clock is frozen, so every timing here can only come from simulated time."""

from __future__ import annotations

import pytest
from support import FakeClock, MemoryGcs, m
from test_mavlink_services import box_items, upload

from autopilot.mavlink.transport import MemoryTransport
from autopilot.sitl.runner import attach_mavlink
from autopilot.sitl.vehicles import vehicle_class


class FrozenWall(FakeClock):
    def wall_s(self) -> float:
        return 1000.0


class H:
    def __init__(self) -> None:
        self.v = vehicle_class("quadcopter")(seed=5)
        self.c = self.v.stack
        self.transport = MemoryTransport()
        self.server = attach_mavlink(self.v, [self.transport], FrozenWall(self.v))
        self.gcs = MemoryGcs(self.transport)
        self.other = MemoryGcs(self.transport, sysid=77, compid=190)
        self.mission = next(s for s in self.server.services if type(s).__name__ == "MissionService")

    def run(self, seconds: float) -> None:
        self.v.run_for(seconds)
        self.gcs.pump()
        self.other.pump()

    def requests(self, gcs=None) -> list[int]:
        g = gcs or self.gcs
        return [
            r.seq
            for r in g.of_type("MISSION_REQUEST") + g.of_type("MISSION_REQUEST_INT")
            if r.target_system == (77 if g is self.other else 255)
        ]

    def acks(self, gcs=None) -> list[int]:
        g = gcs or self.gcs
        return [a.type for a in g.of_type("MISSION_ACK") if a.target_system == (77 if g is self.other else 255)]

    def wait_position(self) -> None:
        assert self.v.run_until(lambda: self.c.home is not None, 30)


@pytest.fixture()
def h():
    h = H()
    h.wait_position()
    assert upload(h, box_items()).type == m.MAV_MISSION_ACCEPTED
    h.gcs.clear()
    return h


def count(n: int, gcs) -> None:
    gcs.send(m.MAVLink_mission_count_message(1, 1, n, 0))


def begin_box_upload(h, wait_s: float) -> list:
    """MISSION_COUNT for the box, wait_s of simulated time, then its first two items; the items."""
    items = box_items()
    count(len(items), h.gcs)
    h.run(wait_s)
    h.gcs.send(items[0])
    h.gcs.send(items[1])
    return items


def test_missing_item_is_requested_again_every_simulated_second(h):
    count(3, h.gcs)
    h.run(0.5)
    assert h.requests() == [0]
    h.run(2.1)  # t = 2.6 s: re-requests just after 1 s and 2 s
    assert h.requests() == [0, 0, 0]
    assert h.mission.upload.requests == 3


def test_upload_cancelled_after_8_simulated_seconds_and_old_mission_kept(h):
    before = list(h.c.mission_items)
    begin_box_upload(h, 0.1)
    h.run(7.8)  # 7.9 s after the count, 7.8 s after the last item
    assert m.MAV_MISSION_OPERATION_CANCELLED not in h.acks()
    h.run(0.3)
    assert h.acks() == [m.MAV_MISSION_OPERATION_CANCELLED]
    assert h.mission.upload is None
    assert h.c.mission_items == before
    assert "Mission upload timed out" in [s.text for s in h.gcs.of_type("STATUSTEXT")]


def test_duplicate_item_is_ignored_and_item_from_the_future_re_requests(h):
    items = box_items()
    count(len(items), h.gcs)
    h.run(0.05)
    h.gcs.send(items[0])
    h.run(0.05)
    h.gcs.send(items[0])  # duplicate
    h.run(0.05)
    assert h.acks() == []  # no INVALID_SEQUENCE, nothing fatal
    assert len(h.mission.upload.items) == 1
    h.gcs.clear()
    h.gcs.send(items[3])  # from the future while 1 is expected
    h.run(0.05)
    assert h.requests() == [1]
    assert h.acks() == []
    for it in items[1:]:
        h.gcs.send(it)
        h.gcs.send(it)  # every item twice
    h.run(0.05)
    # committed once; the duplicate of the last item gets the ACCEPTED ack again
    assert h.acks() == [m.MAV_MISSION_ACCEPTED, m.MAV_MISSION_ACCEPTED]
    assert len(h.c.mission_items) == len(items)
    assert [s.text for s in h.gcs.of_type("STATUSTEXT")].count(f"Flight plan received: {len(items) - 1} items") == 1


def test_new_count_from_the_uploading_gcs_restarts_and_clear_ends_at_once(h):
    before = list(h.c.mission_items)
    begin_box_upload(h, 0.05)
    h.run(0.05)
    h.gcs.clear()
    count(2, h.gcs)  # start again, shorter
    h.run(0.05)
    assert h.requests() == [0]
    assert h.mission.upload.count == 2 and h.mission.upload.items == []
    h.gcs.clear()
    h.gcs.send(m.MAVLink_mission_clear_all_message(1, 1, 0))
    h.run(0.05)
    assert h.acks() == [m.MAV_MISSION_ACCEPTED]
    assert h.mission.upload is None
    assert len(h.c.mission_items) == 1 and before != h.c.mission_items


def test_second_gcs_is_refused_while_an_upload_is_open(h):
    before = list(h.c.mission_items)
    count(4, h.gcs)
    h.run(0.05)
    count(2, h.other)
    h.other.send(m.MAVLink_mission_clear_all_message(1, 1, 0))
    h.run(0.05)
    assert h.acks(h.other) == [m.MAV_MISSION_DENIED, m.MAV_MISSION_DENIED]
    assert h.mission.upload.sysid == 255
    assert h.c.mission_items == before


def test_gcs_cancelling_with_an_ack_ends_the_upload(h):
    count(4, h.gcs)
    h.run(0.05)
    h.gcs.send(m.MAVLink_mission_ack_message(1, 1, m.MAV_MISSION_OPERATION_CANCELLED, 0))
    h.run(0.05)
    assert h.mission.upload is None
    h.gcs.clear()
    h.run(1.5)
    assert h.requests() == []  # no more re-requests


def test_lost_final_ack_is_repeated_when_the_last_item_comes_again(h):
    items = box_items()
    assert upload(h, items).type == m.MAV_MISSION_ACCEPTED
    h.gcs.clear()
    h.gcs.send(items[-1])
    h.run(0.05)
    assert h.acks() == [m.MAV_MISSION_ACCEPTED]
    h.gcs.clear()
    h.gcs.send(items[2])  # not the last item: a stray, ignored
    h.other.send(items[-1])  # another GCS: ignored
    h.run(0.05)
    assert h.acks() == [] and h.acks(h.other) == []


def test_refused_item_keeps_old_mission_and_ends_upload(h):
    before = list(h.c.mission_items)
    items = box_items()
    bad = items[:2] + [
        m.MAVLink_mission_item_int_message(1, 1, 2, 6, m.MAV_CMD_DO_PARACHUTE, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0)
    ]
    assert upload(h, bad).type == m.MAV_MISSION_UNSUPPORTED
    assert h.mission.upload is None and h.c.mission_items == before


def test_download_answers_any_seq_in_any_order(h):
    n = len(h.c.mission_items)
    for seq in (3, 1, n - 1, 0, 3):
        h.gcs.send(m.MAVLink_mission_request_int_message(1, 1, seq, 0))
    h.gcs.send(m.MAVLink_mission_request_int_message(1, 1, n, 0))
    h.run(0.05)
    assert [x.seq for x in h.gcs.of_type("MISSION_ITEM_INT")] == [3, 1, n - 1, 0, 3]
    assert h.acks() == [m.MAV_MISSION_INVALID_SEQUENCE]
