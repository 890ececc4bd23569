"""TCP ports: is one free, who holds it, and the demo's choice of its three ports.

Who holds a port is read from Linux's ``/proc/net/tcp`` and ``/proc/net/tcp6`` (the listening
socket's inode) and ``/proc/<pid>/fd`` (which process has that socket open). Other users'
processes cannot be seen without root, and other systems have no ``/proc``: then the holder is
unknown (None), never a guess.
"""

from __future__ import annotations

import errno
import logging
import socket
from dataclasses import dataclass
from pathlib import Path

from robot_core.errors import HexapodError

log = logging.getLogger(__name__)

TCP_LISTEN = 0x0A
"""The state code of a listening socket in /proc/net/tcp."""
PORT_SEARCH_SPAN = 100
"""How many ports above a busy default the demo tries before giving up."""


class PortError(HexapodError):
    """A port of the demo cannot be used (the message says which and what to do)."""


class PortInUse(PortError):
    """A port the user asked for is taken (the message says by whom and what to do)."""


@dataclass(frozen=True)
class PortHolder:
    """A process that has a listening socket on a port open."""

    pid: int
    command: str

    def __str__(self) -> str:
        return f"pid {self.pid} ({self.command})" if self.command else f"pid {self.pid}"


def port_free(port: int, host: str = "127.0.0.1") -> bool:
    """True if a server could listen on ``host:port`` now (a probe bind, as servers do it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError as exc:
            if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                return False
            raise
    return True


def listening_inodes(proc_net_tcp: str, port: int) -> set[int]:
    """Inodes of the sockets listening on ``port`` in the text of /proc/net/tcp or tcp6."""
    inodes: set[int] = set()
    for line in proc_net_tcp.splitlines()[1:]:
        fields = line.split()
        if len(fields) < 10:
            continue
        local, state, inode = fields[1], fields[3], fields[9]
        if int(state, 16) == TCP_LISTEN and int(local.rsplit(":", 1)[1], 16) == port:
            inodes.add(int(inode))
    return inodes


def port_holder(port: int, proc: Path = Path("/proc")) -> PortHolder | None:
    """The process listening on ``port``, where /proc shows it; None when unknown."""
    inodes: set[int] = set()
    for table in ("net/tcp", "net/tcp6"):
        try:
            inodes |= listening_inodes((proc / table).read_text(), port)
        except OSError:
            continue
    inodes.discard(0)
    if not inodes:
        return None
    targets = {f"socket:[{inode}]" for inode in inodes}
    for pid_dir in proc.iterdir():
        if not pid_dir.name.isdigit():
            continue
        try:
            fds = list((pid_dir / "fd").iterdir())
        except OSError:  # gone, or someone else's
            continue
        for fd in fds:
            try:
                if str(fd.readlink()) in targets:
                    return PortHolder(int(pid_dir.name), _command(pid_dir))
            except OSError:
                continue
    return None


def _command(pid_dir: Path) -> str:
    try:
        raw = (pid_dir / "cmdline").read_bytes()
    except OSError:
        return ""
    return " ".join(part.decode(errors="replace") for part in raw.split(b"\0") if part)[:120]


def describe_holder(port: int) -> str:
    """``"in use by pid 123 (python3 -m server)"`` or ``"in use"`` when the holder is unknown."""
    holder = port_holder(port)
    return f"in use by {holder}" if holder else "in use"


@dataclass(frozen=True)
class PortRequest:
    """One port of the demo: its option, the value and whether the user gave it."""

    option: str
    """The command-line option that sets it, e.g. ``--port``."""
    what: str
    port: int
    explicit: bool
    host: str = "127.0.0.1"
    """The address the port will be bound on."""


def choose_ports(requests: list[PortRequest]) -> list[int]:
    """A free port for each request, in order.

    A port the user gave must be free (else :class:`PortInUse` saying which port, who holds
    it and which option picks another); a default that is busy is replaced by the next free
    port above it, and that choice is logged."""
    chosen: list[int] = []
    for request in requests:
        host = request.host
        try:
            free = port_free(request.port, host)
        except OSError as exc:  # e.g. an address that is not this machine's
            raise PortError(
                f"cannot listen on {host}:{request.port} ({request.what}): {exc.strerror}"
            ) from exc
        if free and request.port not in chosen:
            chosen.append(request.port)
            continue
        holder = describe_holder(request.port) if request.port not in chosen else "taken"
        if request.explicit:
            raise PortInUse(
                f"port {request.port} ({request.what}, {request.option}) is {holder}; "
                f"pick another with {request.option} PORT" + _suggestion(request, chosen, host)
            )
        replacement = _next_free(request.port, chosen, host)
        if replacement is None:
            raise PortInUse(
                f"port {request.port} ({request.what}) and the {PORT_SEARCH_SPAN} above it are "
                f"in use; pick a free one with {request.option} PORT"
            )
        log.warning(
            "port %d (%s) is %s: using %d instead (%s chooses)",
            request.port, request.what, holder, replacement, request.option,
        )  # fmt: skip
        chosen.append(replacement)
    return chosen


def _next_free(port: int, taken: list[int], host: str) -> int | None:
    for candidate in range(port + 1, min(port + 1 + PORT_SEARCH_SPAN, 65536)):
        if candidate not in taken and port_free(candidate, host):
            return candidate
    return None


def _suggestion(request: PortRequest, taken: list[int], host: str) -> str:
    free = _next_free(request.port, taken, host)
    return f" (e.g. {request.option} {free}, which is free)" if free is not None else ""
