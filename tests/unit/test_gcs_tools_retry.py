"""gcs_tools off the happy path, pure parts: the back-off schedule, GCS heartbeats paced by
vehicle time, and the exit code of a transfer that runs out of time."""

from __future__ import annotations

import pytest

from gcs_tools.connect import Backoff, VehicleLink
from gcs_tools.errors import EXIT_TIMEOUT, MissionTimeoutError, ParamTimeoutError


def test_backoff_grows_by_the_factor_up_to_the_cap_and_stops_after_the_attempts():
    b = Backoff(0.4, 1.5, 2.0, attempts=7)
    waits = [b.next() for _ in range(8)]
    assert waits[:7] == pytest.approx([0.4, 0.6, 0.9, 1.35, 2.0, 2.0, 2.0])
    assert waits[7] is None
    b.reset()
    assert b.next() == 0.4
    with pytest.raises(ValueError):
        Backoff(0.0)


@pytest.fixture
def link():
    lk = VehicleLink("udpin:127.0.0.1:0")
    yield lk
    lk.close()


def test_gcs_heartbeat_is_due_once_per_second_of_vehicle_time(link):
    # a vehicle at speedup 20: one vehicle second per 0.05 wall seconds
    link.clock.update(0, wall=10.0)
    link.clock.update(1000, wall=10.05)
    link._last_gcs_heartbeat, link._last_gcs_heartbeat_vehicle_s = 10.05, 1.0
    link.clock.update(1500, wall=10.075)
    assert not link.heartbeat_due(10.075)  # 0.5 vehicle s
    link.clock.update(2000, wall=10.1)
    assert link.heartbeat_due(10.1)  # 1 vehicle s, 0.05 wall s


def test_before_the_vehicle_clock_is_known_the_wall_clock_paces_heartbeats(link):
    assert link.heartbeat_due(0.0)
    link.send_heartbeat()
    t = link._last_gcs_heartbeat
    assert not link.heartbeat_due(t + 0.5) and link.heartbeat_due(t + 1.0)


def test_transfer_timeouts_exit_4():
    assert MissionTimeoutError("x").exit_code == EXIT_TIMEOUT == ParamTimeoutError("y").exit_code
