"""Builds a vehicle with its MAVLink server and runs it, paced to wall clock x speedup."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

from autopilot.mavlink.access import WriteGate
from autopilot.mavlink.server import MavlinkServer
from autopilot.mavlink.services.commands import CommandService
from autopilot.mavlink.services.guided import GuidedService
from autopilot.mavlink.services.heartbeat import FtpRefusalService, HeartbeatService
from autopilot.mavlink.services.mission import MissionService
from autopilot.mavlink.services.params import ParamService
from autopilot.mavlink.services.telemetry import TelemetryService
from autopilot.mavlink.signing import SigningPolicy, SigningService
from autopilot.mavlink.transport import Transport
from autopilot.sitl.pacer import Pacer

MAVLINK_HZ = 50
PACE_HZ = 100
# numba's import and cache load cost seconds of CPU; at a slower pace the physics step it
# speeds up costs a few percent of a core, which would not repay that in a typical run
COMPILE_MIN_SPEEDUP = 4.0
# a paced run at COMPILE_MIN_SPEEDUP or more loads its compiled physics only once it has flown
# BEHIND_SIM_S of simulated time behind its pace since the warm-up (Pacer.overruns counts the
# pace checks, PACE_HZ a simulated second, that were late): a run that keeps pace on the Python
# step (a short test flight) never pays the ~2.5 s of CPU, and a moment's lag on a busy machine
# does not make it pay them; the compiled step gives the same bits, so when it comes in does
# not change the trajectory
BEHIND_SIM_S = 5.0


@dataclass
class RunOptions:
    speedup: float = 1.0
    duration_s: float | None = None  # stop after this much simulated time
    warm_up: bool = False  # run vehicle.warm_up() in a thread after the first tick


def attach_mavlink(
    vehicle,
    transports: list[Transport],
    pacer: Pacer,
    can_mirror=None,
    signing: SigningPolicy | None = None,
    trusted: tuple[int, ...] = (),
) -> MavlinkServer:
    """Create the MAVLink server for a registered vehicle and schedule it at MAVLINK_HZ.
    `signing` holds the key (none: signing off until a SETUP_SIGNING); links whose index is
    in `trusted` accept unsigned frames."""
    c = vehicle.stack
    server = MavlinkServer(
        sysid=int(c.params["SYSID_THISMAV"]), compid=1, signing=signing if signing is not None else SigningPolicy()
    )
    server.gate = WriteGate(server, c.params)
    for t in transports:
        link = server.add_link(t)
        link.trusted = link.index in trusted
    telemetry = TelemetryService(server, c, vehicle.messages(server).builders())
    server.add_service(HeartbeatService(server, c, vehicle.MAV_TYPE, vehicle.banner()))
    server.add_service(ParamService(server, c, c.params))
    server.add_service(telemetry)
    commands = CommandService(server, c, telemetry)
    server.add_service(commands)
    if can_mirror is not None:
        from autopilot.mavlink.services.can_forward import CanForwardService

        server.add_service(CanForwardService(server, c, can_mirror, commands))
    server.add_service(MissionService(server, c))
    server.add_service(GuidedService(server, c))
    server.add_service(FtpRefusalService(server, c))
    server.add_service(SigningService(server, c, server.signing))
    server.wall_clock = pacer.wall_s
    vehicle.add_task("mavlink", MAVLINK_HZ, server.poll)  # the poll reads the pacer's wall clock
    return server


@dataclass
class Runner:
    vehicle: object
    server: MavlinkServer
    pacer: Pacer
    options: RunOptions
    stop_event: threading.Event = field(default_factory=threading.Event)
    closers: list = field(default_factory=list)  # sinks to flush and close on exit
    # the Pacer.overruns count at which run() loads the compiled physics (set by _warm_up)
    compile_at: int | None = None

    def _warm_up(self) -> None:
        """After the first HEARTBEAT, in a thread: the vehicle's deferred work, then its
        compiled physics when running unpaced; at COMPILE_MIN_SPEEDUP or faster, arms
        `compile_at` so that run() loads it once the loop falls behind its pace."""
        self.vehicle.warm_up()
        speedup = self.options.speedup
        if speedup == 0:
            self.vehicle.use_compiled_physics()
        elif speedup >= COMPILE_MIN_SPEEDUP:
            self.compile_at = self.pacer.overruns + int(BEHIND_SIM_S * PACE_HZ)

    def _compile_if_behind(self) -> None:
        """Load the compiled physics in a thread once the pacer has counted `compile_at` overruns."""
        if self.compile_at is not None and self.pacer.overruns >= self.compile_at:
            self.compile_at = None
            threading.Thread(target=self.vehicle.use_compiled_physics, name="compile", daemon=True).start()

    def run(self) -> None:
        sched = self.vehicle.sched
        pace_every = sched.base_rate_hz // PACE_HZ
        end_us = None if self.options.duration_s is None else int(self.options.duration_s * 1e6)
        warm_up = self.options.warm_up
        if warm_up:
            self.vehicle.prepare()
        self.pacer.reset(sched.time_us)
        try:
            while not self.stop_event.is_set():
                sched.run_ticks(pace_every)
                if warm_up:  # the first HEARTBEAT went out at tick 0
                    warm_up = False
                    threading.Thread(target=self._warm_up, name="warm-up", daemon=True).start()
                self.pacer.pace(sched.time_us)
                self._compile_if_behind()
                if end_us is not None and sched.time_us >= end_us:
                    break
        finally:
            for close in self.closers:
                close()
            self.server.close()
