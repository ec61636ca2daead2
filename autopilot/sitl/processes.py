"""Command lines for the emulator and the ground tools run as child processes: one place for
the pytest plugin, the end-to-end tests and the benchmarks to build `python -m autopilot run`."""

from __future__ import annotations

import subprocess
import sys


def module_argv(module: str, *args: str) -> list[str]:
    """`python -m module args...` with this interpreter."""
    return [sys.executable, "-m", module, *args]


def vehicle_argv(
    *mavlink: str,
    plant: str | None = None,
    seed: int | None = None,
    speedup: float | None = None,
    duration_s: float | None = None,
    extra: tuple | list = (),
) -> list[str]:
    """`python -m autopilot run` with one --mavlink per endpoint (in order), the options that are
    given, then `extra` as it is."""
    args = ["run"]
    for flag, value in (("--plant", plant), ("--seed", seed), ("--speedup", speedup), ("--duration", duration_s)):
        if value is not None:
            args += [flag, str(value)]
    for url in mavlink:
        args += ["--mavlink", url]
    return module_argv("autopilot", *args, *extra)


def spawn(
    argv: list[str], cwd: str | None = None, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw
) -> subprocess.Popen:
    """Popen in text mode, both output streams piped unless told otherwise."""
    return subprocess.Popen(argv, cwd=cwd, stdout=stdout, stderr=stderr, text=True, **kw)


def spawn_vehicle(*mavlink: str, cwd: str | None = None, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **opts):
    """A vehicle process (see vehicle_argv for the options)."""
    return spawn(vehicle_argv(*mavlink, **opts), cwd=cwd, stdout=stdout, stderr=stderr)


def free_port(kind: int | None = None) -> int:
    """A port on 127.0.0.1 free now (UDP unless `kind` is another socket type)."""
    import socket

    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM if kind is None else kind)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def run_captured(argv: list[str], cwd: str | None = None, timeout: float | None = None) -> subprocess.CompletedProcess:
    """Run to the end with both output streams captured as text (TimeoutExpired past `timeout`)."""
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout)
