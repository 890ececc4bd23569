"""The demo's processes and their resident memory, open file descriptors and threads, from
/proc (Linux).

The demo's parts are found by their command lines: the server is ``-m hexapod.server`` with the
console's ``--port``, robot-core is ``-m robot_core.bus.node`` listening on the endpoint
the server connects to. So a soak measures the same processes whether it started the demo
itself or was pointed at one that runs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "ProcSample",
    "ProcessNotFound",
    "children",
    "find_demo_processes",
    "sample",
    "sample_all",
]

PROC = Path("/proc")
_PAGE_BYTES = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


class ProcessNotFound(RuntimeError):
    """A part of the demo is not running (or /proc is not there)."""


@dataclass(frozen=True)
class ProcSample:
    """One process at one moment."""

    pid: int
    rss_bytes: int
    open_fds: int
    threads: int


def _cmdline(pid: int) -> list[str]:
    try:
        raw = (PROC / str(pid) / "cmdline").read_bytes()
    except OSError:
        return []
    return [part.decode(errors="replace") for part in raw.split(b"\0") if part]


def _option(argv: list[str], name: str) -> list[str]:
    """Every value of ``--name VALUE`` / ``--name=VALUE`` in ``argv``."""
    values = []
    for i, arg in enumerate(argv):
        if arg == name and i + 1 < len(argv):
            values.append(argv[i + 1])
        elif arg.startswith(name + "="):
            values.append(arg.split("=", 1)[1])
    return values


def _module(argv: list[str]) -> str | None:
    values = _option(argv, "-m")
    return values[0] if values else None


def _all_pids() -> list[int]:
    if not PROC.is_dir():
        raise ProcessNotFound("no /proc here: the soak measures processes on Linux only")
    return sorted(int(p.name) for p in PROC.iterdir() if p.name.isdigit())


def find_demo_processes(http_port: int) -> dict[str, int]:
    """``{"server": pid, "robot-core": pid}`` of the demo whose console is on ``http_port``;
    :class:`ProcessNotFound` naming what is missing."""
    argvs = {pid: _cmdline(pid) for pid in _all_pids()}
    servers = [
        pid
        for pid, argv in argvs.items()
        if _module(argv) == "hexapod.server" and str(http_port) in _option(argv, "--port")
    ]
    if not servers:
        raise ProcessNotFound(
            f"no console server (python -m hexapod.server --port {http_port}) runs"
        )
    server = servers[0]
    endpoints = set(_option(argvs[server], "--connect"))
    cores = [
        pid
        for pid, argv in argvs.items()
        if _module(argv) == "robot_core.bus.node" and endpoints & set(_option(argv, "--listen"))
    ]
    if not cores:
        raise ProcessNotFound(
            f"no robot-core listening on the server's endpoint(s) {sorted(endpoints)}"
        )
    return {"server": server, "robot-core": cores[0]}


def children(pid: int) -> list[int]:
    """The live child processes of ``pid`` (robot-core's workers: mapping, planning, the sim's
    camera renderer), from each process's parent in ``/proc/PID/stat``."""
    found = []
    for child in _all_pids():
        try:
            stat = (PROC / str(child) / "stat").read_text()
        except OSError:
            continue
        # "pid (comm) state ppid ...": comm may hold spaces and parentheses; split after it.
        fields = stat.rsplit(")", 1)[-1].split()
        if len(fields) > 1 and fields[1] == str(pid):
            found.append(child)
    return found


def sample_all(pids: list[int]) -> ProcSample | None:
    """The sum of :func:`sample` over ``pids`` that still run (``pid`` 0); None: none does."""
    samples = []
    for pid in pids:
        try:
            samples.append(sample(pid))
        except ProcessNotFound:
            continue
    if not samples:
        return None
    return ProcSample(
        0,
        sum(s.rss_bytes for s in samples),
        sum(s.open_fds for s in samples),
        sum(s.threads for s in samples),
    )


def sample(pid: int) -> ProcSample:
    """RSS, open fds and threads of ``pid`` now; :class:`ProcessNotFound` once it is gone."""
    base = PROC / str(pid)
    try:
        statm = (base / "statm").read_text().split()
        status = (base / "status").read_text()
        fds = len(os.listdir(base / "fd"))
    except (FileNotFoundError, ProcessLookupError) as exc:
        raise ProcessNotFound(f"process {pid} is gone") from exc
    threads = 0
    for line in status.splitlines():
        if line.startswith("Threads:"):
            threads = int(line.split()[1])
    return ProcSample(pid, int(statm[1]) * _PAGE_BYTES, fds, threads)
