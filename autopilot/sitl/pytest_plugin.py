"""pytest plugin for users' CI: fly a GCS script or a mission against a SITL vehicle and
check the flight against a recorded reference tlog.

    def test_my_mission(sitl, tmp_path):
        v = sitl(seed=1, speedup=10)                       # vehicle process, UDP on loopback
        run_my_gcs_script(v.connect_url)                   # e.g. gcs_tools fly-mission
        v.stop()
        assert_matches_reference(v.tlog, "tests/data/my_mission.tlog")

Re-record the references with `pytest --mavsitl-rerecord` (or MAVSITL_RERECORD=1): the run's
tlog is copied over the reference and the check passes. Enabled by the `pytest11` entry point
of this package, so any project that installs it gets the `sitl` fixture."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
from dataclasses import dataclass

import pytest

from autopilot.sitl.processes import free_port, spawn_vehicle

RERECORD_ENV = "MAVSITL_RERECORD"
_rerecord = False


def pytest_addoption(parser) -> None:
    parser.addoption(
        "--mavsitl-rerecord",
        action="store_true",
        default=False,
        help="overwrite reference tlogs with this run's flights",
    )


def pytest_configure(config) -> None:
    global _rerecord
    _rerecord = bool(config.getoption("--mavsitl-rerecord", default=False)) or os.environ.get(RERECORD_ENV) == "1"


def rerecording() -> bool:
    return _rerecord or os.environ.get(RERECORD_ENV) == "1"


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that is free now (the vehicle binds it next)."""
    return free_port(socket.SOCK_DGRAM)


def free_tcp_port() -> int:
    """A TCP port on 127.0.0.1 that is free now (a server binds it next)."""
    return free_port(socket.SOCK_STREAM)


@dataclass
class SitlProcess:
    """A running vehicle: connect a GCS to `connect_url`; `tlog` is its recording."""

    proc: subprocess.Popen
    port: int
    tlog: str

    @property
    def connect_url(self) -> str:
        return f"udpin:127.0.0.1:{self.port}"

    def stop(self, timeout_s: float = 10.0) -> int:
        """SIGTERM (the vehicle flushes its tlog), then wait; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        return self.proc.returncode


def start_sitl(
    tlog: str,
    plant: str = "quadcopter",
    seed: int = 0,
    speedup: float = 10.0,
    params: str | None = None,
    controller: str | None = None,
    extra: tuple = (),
) -> SitlProcess:
    port = free_udp_port()
    opts = ["--tlog", tlog, *extra]
    if params:
        opts += ["--params", params]
    if controller:
        opts += ["--controller", controller]
    proc = spawn_vehicle(
        f"udpout:127.0.0.1:{port}", plant=plant, seed=seed, speedup=speedup, extra=opts, stdout=subprocess.DEVNULL
    )
    return SitlProcess(proc, port, tlog)


@pytest.fixture()
def sitl(tmp_path):
    """Factory fixture: sitl(**options) starts a vehicle (see start_sitl); all are stopped at
    teardown."""
    started: list[SitlProcess] = []

    def make(**kw) -> SitlProcess:
        v = start_sitl(str(tmp_path / f"flight{len(started)}.tlog"), **kw)
        started.append(v)
        return v

    yield make
    for v in started:
        v.stop()


def assert_matches_reference(
    run_tlog: str,
    reference: str,
    tolerances: dict | None = None,
    align: str = "arm",
    fields=None,
    start_s: float | None = None,
    time_tol_s: float = 0.0,
    end_s: float | None = None,
) -> None:
    """Fail with 'FIELD at t=...: value ..., reference ..., tolerance ...' unless the run
    matches the reference (between aligned times `start_s` and `end_s`, if given; leading or
    lagging it by up to `time_tol_s`); with re-recording on, replace the reference instead."""
    from gcs_tools.tlogcompare import compare_tlogs

    if rerecording():
        os.makedirs(os.path.dirname(os.path.abspath(reference)), exist_ok=True)
        shutil.copyfile(run_tlog, reference)
        return
    if not os.path.exists(reference):
        raise AssertionError(f"no reference {reference}: record it with pytest --mavsitl-rerecord")
    result = compare_tlogs(
        run_tlog,
        reference,
        fields=fields,
        tolerances=tolerances,
        align=align,
        start_s=start_s,
        time_tol_s=time_tol_s,
        end_s=end_s,
    )
    if not result.passed:
        raise AssertionError(result.failure_message())
