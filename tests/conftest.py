import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault("MAVLINK20", "1")
# as python -m autopilot does (autopilot/__main__.py): the matrices are too small for OpenBLAS's
# threads, which on two cores only compete with the other test worker; before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Seconds the longest paced end-to-end tests take (./run-tests' second pass, --durations, setup
# and call, means over their parameters, 2026-12-18 on the idle 2-core machine): the pass is
# started longest first so that no long flight is left to run alone at its end. Tests not
# listed count 0 and keep their order after the listed ones. A module whose tests share a
# module-scoped fixture (a vehicle) is moved as one block, so the fixture is still set up once
# per worker.
LONG_TESTS_S = {
    "e2e/test_link_faults.py::test_fly_mission_at_50_percent_loss_completes_or_leaves_the_vehicle_safe": 19.4,
    "e2e/test_reference_flights.py::test_airship_profile_matches_its_reference_flight": 17.7,
    "e2e/test_link_faults.py::test_params_dump_complete_at_50_percent_loss": 16.3,
    "e2e/test_dora_udp.py::test_dora_flies_three_hover_points_over_udp": 14.1,
    "e2e/test_link_faults.py::test_gcs_failsafe_in_simulated_time_at_two_speedups_despite_a_second_gcs": 13.2,
    "e2e/test_kill9.py::test_kill9_during_a_flight_leaves_a_readable_tlog_losing_at_most_a_second": 10.8,
    "e2e/test_udp_flights.py::test_fly_mission_over_udp_follows_the_waypoints": 10.3,
    "e2e/test_link_faults.py::test_fly_mission_completes_at_30_percent_loss": 10.2,
    "e2e/test_reference_flights.py::test_the_comparison_fails_when_a_gain_is_changed": 9.8,
    "e2e/test_reference_flights.py::test_box_mission_matches_its_reference_flight": 9.7,
    "e2e/test_b747_udp.py::test_fly_mission_over_udp_passes_every_waypoint": 8.9,
    "e2e/test_signing_udp.py::test_signed_gcs_flies_the_box_while_an_unsigned_peer_is_ignored": 8.8,
    "e2e/test_plan_fence_rally.py::test_plan_with_fence_breach_returns_to_the_rally_point": 8.4,
    "e2e/test_airship_udp.py::test_altitude_profile_mission_over_udp": 5.6,
    "e2e/test_mavproxy_signing.py::test_mavproxy_signing_setup_then_only_the_keyed_client_is_heard": 5.3,
    "e2e/test_can_routes.py::test_mavcan_forwards_the_bus_over_the_gcs_udp_link": 4.8,
    "e2e/test_airship_udp.py::test_a_gust_triggered_over_udp_lifts_and_releases_the_airship": 4.7,
    "e2e/test_signing_udp.py::test_a_replayed_signed_frame_is_refused_before_and_after_a_restart": 3.8,
    "e2e/test_can_routes.py::test_slcan_pty_route_reaches_another_process": 3.7,
    "e2e/test_link_faults.py::test_mission_round_trip_through_the_external_proxy": 3.1,
    "e2e/test_udp_flights.py::test_altitude_ramp_climbs_at_the_requested_rate": 3.0,
    "e2e/test_reference_flights.py::test_b747_waypoints_match_their_reference_flight": 2.9,
    # its three tests share one keyed vehicle (27 s in all, 19 of them recording at speedup 1)
    "e2e/test_gcs_tools_signing.py": 26.8,
}
WHOLE_MODULES = {"e2e/test_gcs_tools_signing.py"}


def _key(item) -> tuple[str, str]:
    """(module, module::function) of an item, relative to tests/."""
    module = os.path.relpath(str(item.path), os.path.dirname(__file__)).replace(os.sep, "/")
    return module, f"{module}::{item.originalname}"


def longest_first(items: list, workers: int, worksteal: bool) -> list:
    """`items` longest first by LONG_TESTS_S (blocks for WHOLE_MODULES). Work-stealing hands
    each of the `workers` a contiguous share and steals from the end of a share, so there the
    sorted units are dealt round-robin into the shares: each share runs its longest first."""
    units: list[list] = []
    blocks: dict[str, list] = {}
    for item in items:
        module, name = _key(item)
        if module in WHOLE_MODULES:
            if module not in blocks:
                blocks[module] = []
                units.append(blocks[module])
            blocks[module].append(item)
        else:
            units.append([item])

    def weight(unit) -> float:
        module, name = _key(unit[0])
        return LONG_TESTS_S.get(module if module in WHOLE_MODULES else name, 0)

    units.sort(key=weight, reverse=True)  # stable: the unlisted keep their order
    if worksteal and workers > 1:
        units = [u for k in range(workers) for u in units[k::workers]]
    return [item for unit in units for item in unit]


def pytest_collection_modifyitems(config, items):
    """Reorder the paced e2e tests in place (./run-tests' second pass) with `longest_first`."""
    where = [
        i for i, item in enumerate(items) if item.get_closest_marker("e2e") and not item.get_closest_marker("unpaced")
    ]
    if len(where) < 2:
        return
    workers = getattr(config.option, "numprocesses", None)
    workers = workers if isinstance(workers, int) else 1
    worksteal = getattr(config.option, "dist", "") == "worksteal"
    for i, item in zip(where, longest_first([items[i] for i in where], workers, worksteal)):
        items[i] = item
