"""robot-core (with the sim) and the console server as subprocesses on free loopback ports.

The shipped way to run the whole stack from a program: the latency benchmark, the wheel smoke
test and the integration tests use it. It needs the runtime dependencies only (HTTP through
:mod:`urllib`). A :class:`Stack`:

1. starts ``python -m robot_core.bus.node`` listening on a loopback Zenoh endpoint and
   ``python -m hexapod.server`` connected to it, each in its own process group, with its output in a
   log file;
2. waits until the server answers ``/api/info`` and then until the robot is online *via the
   API* (listed in ``/api/robots`` and with a state at ``/api/robots/{id}/state``);
3. stops with SIGINT (the server first), SIGKILLs what has not exited after ``timeout_s``,
   and checks that every process is gone, grandchildren included (their process groups are
   empty): :meth:`Stack.stop` returns a :class:`StopReport` saying so.

Every wait is on a condition with a timeout; a part that dies while waited for raises
:class:`StackError` at once, with its log. Usage::

    with running_stack(Path("logs")) as stack:
        print(stack.url, stack.state()["mode"])
"""

from __future__ import annotations

import json
import logging
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, TypeVar

from robot_core.errors import HexapodError

__all__ = [
    "Stack",
    "StackError",
    "StackOptions",
    "StackPorts",
    "StackProcess",
    "StackTimeout",
    "StopReport",
    "free_port",
    "running_stack",
    "spawn",
    "wait_for",
]

log = logging.getLogger(__name__)
T = TypeVar("T")

LOOPBACK = "127.0.0.1"
SERVER_TIMEOUT_S = 30.0
"""How long the server may take to answer (imports of FastAPI and Viser included)."""
ONLINE_TIMEOUT_S = 30.0
"""How long robot-core may take to appear online (PyBullet start-up included)."""
STOP_TIMEOUT_S = 5.0
LEFTOVER_GRACE_S = 1.0
"""What the pytest plugin gives a grandchild to exit by itself after its parent (robot-core's
multiprocessing resource tracker reads its parent's end) before calling it left behind;
:meth:`Stack.stop`'s default is 0 (kill at once)."""


class StackError(HexapodError, RuntimeError):
    """A part of the stack did not start, died, or did not answer."""


class StackTimeout(StackError, TimeoutError):
    """A condition waited for did not come true in time."""


def free_port(host: str = LOOPBACK) -> int:
    """A TCP port on ``host`` that was free a moment ago (bind to port 0)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


def wait_for(
    condition: Callable[[], T | None], timeout_s: float, what: str, poll_s: float = 0.02
) -> T:
    """The first truthy value of ``condition()``; :class:`StackTimeout` naming ``what``."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise StackTimeout(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(poll_s)


@dataclass
class StackProcess:
    """A child process in its own process group, its output going to a log file."""

    name: str
    popen: subprocess.Popen[bytes]
    log_path: Path
    killed: bool = False
    """True once :meth:`stop` had to SIGKILL it (it ignored the signal it was sent)."""
    left_behind: bool = False
    """True once :meth:`stop` found (and killed) members of its group that outlived it."""

    @property
    def pid(self) -> int:
        return int(self.popen.pid)

    def alive(self) -> bool:
        return self.popen.poll() is None

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def group_alive(self) -> bool:
        """True while any live process of this child's process group exists (itself included).

        A zombie does not count: it has exited and holds nothing, and where PID 1 does not
        reap orphans (a container) one outlives its parent for good — robot-core's
        multiprocessing resource tracker does."""
        try:
            os.killpg(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # a member exists but belongs to someone else
            return True
        states = group_states(self.pid)
        return states is None or any(state != "Z" for state in states)

    def stop(
        self, sig: int = signal.SIGINT, timeout_s: float = STOP_TIMEOUT_S, grace_s: float = 0.0
    ) -> int:
        """Send ``sig`` and wait; SIGKILL the whole group if it has not exited in ``timeout_s``.
        Members of the group still alive ``grace_s`` after it exited are left behind (killed).

        Returns the exit status (negative: killed by that signal)."""
        if self.alive():
            self.popen.send_signal(sig)
            try:
                self.popen.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                log.warning("%s (pid %d) ignored %s: killing it", self.name, self.pid, sig)
                self.killed = True
                self._kill_group()
                self.popen.wait()
        if self.group_alive() and not self._group_ends_within(grace_s):
            # a grandchild outlived its parent
            log.warning("%s left processes behind in group %d: killing them", self.name, self.pid)
            self.left_behind = True
            self._kill_group()
            try:
                wait_for(lambda: not self.group_alive(), 2.0, f"group {self.pid} to be gone")
            except StackTimeout as exc:  # reported by group_alive() / StopReport.still_alive
                log.error("%s: %s", self.name, exc)
        return int(self.popen.returncode)

    def _group_ends_within(self, timeout_s: float) -> bool:
        try:
            wait_for(lambda: not self.group_alive(), timeout_s, f"group {self.pid} to end")
        except StackTimeout:
            return False
        return True

    def _kill_group(self) -> None:
        with suppress(ProcessLookupError):
            os.killpg(self.pid, signal.SIGKILL)


def group_states(pgid: int) -> list[str] | None:
    """The states (``R``, ``S``, ``Z``, ...) of the processes in group ``pgid`` from /proc;
    None where there is no /proc."""
    proc = Path("/proc")
    if not proc.is_dir():
        return None
    states = []
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue  # gone meanwhile
        if len(fields) > 2 and fields[2] == str(pgid):  # state, ppid, pgrp
            states.append(fields[0])
    return states


def spawn(
    name: str,
    args: list[str],
    log_dir: Path,
    cwd: Path | None = None,
    python: str = sys.executable,
) -> StackProcess:
    """``python *args`` in a new process group, stdout and stderr to ``log_dir/name-*.log``."""
    log_dir.mkdir(parents=True, exist_ok=True)
    log_path = log_dir / f"{name}-{time.monotonic_ns()}.log"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    with open(log_path, "wb") as out:
        popen = subprocess.Popen(
            [python, *args],
            cwd=cwd,
            stdout=out,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,
        )
    return StackProcess(name, popen, log_path)


@dataclass(frozen=True)
class StackOptions:
    """What to run: the robot, its hardware backend and where the children run."""

    robot_id: str = "hexapod"
    hardware: str = "sim"
    scene: str = "room"
    camera: bool = True
    config: Path | None = None
    """Robot config TOML passed to both parts (None: the built-in defaults)."""
    seed: int | None = None
    cwd: Path | None = None
    """Working directory of the children (None: this process's)."""
    python: str = sys.executable
    token: str | None = None
    """The server's access token (``--token``); sent as a bearer token by :meth:`Stack.request`."""
    trace_commands: Path | None = None
    """robot-core writes its command timings there when it stops (``--trace-commands``)."""
    sim_camera: str | None = None
    """``--sim-camera`` (``process`` or ``thread``); None: robot-core's default."""


@dataclass(frozen=True)
class StackPorts:
    """The loopback ports of one stack: HTTP (REST + page), the 3D view and Zenoh."""

    http: int
    viser: int
    zenoh: int

    @classmethod
    def free(cls) -> StackPorts:
        return cls(http=free_port(), viser=free_port(), zenoh=free_port())


@dataclass(frozen=True)
class StopReport:
    """How a stack stopped: each part's exit status, and what had to be killed."""

    exit_codes: dict[str, int]
    killed: tuple[str, ...]
    """Parts that did not exit on SIGINT within the timeout (SIGKILLed)."""
    leftovers: tuple[str, ...]
    """Parts whose processes (grandchildren) outlived them and were killed."""
    still_alive: tuple[str, ...]
    """Parts with a process still alive after all that (should never happen)."""

    @property
    def clean(self) -> bool:
        """Every part exited by itself with status 0 and nothing was left behind."""
        return (
            not self.killed
            and not self.leftovers
            and not self.still_alive
            and all(code == 0 for code in self.exit_codes.values())
        )


@dataclass
class Stack:
    """robot-core and the server as two processes talking over Zenoh on loopback."""

    log_dir: Path
    options: StackOptions = field(default_factory=StackOptions)
    ports: StackPorts = field(default_factory=StackPorts.free)
    core: StackProcess | None = None
    server: StackProcess | None = None

    @property
    def robot_id(self) -> str:
        return self.options.robot_id

    @property
    def endpoint(self) -> str:
        """robot-core's Zenoh listen endpoint."""
        return f"tcp/{LOOPBACK}:{self.ports.zenoh}"

    @property
    def url(self) -> str:
        """The console's base URL (no trailing slash)."""
        return f"http://{LOOPBACK}:{self.ports.http}"

    @property
    def viser_url(self) -> str:
        return f"http://{LOOPBACK}:{self.ports.viser}"

    def processes(self) -> list[StackProcess]:
        return [p for p in (self.core, self.server) if p is not None]

    # -- starting ---------------------------------------------------------------------------

    def start(self, also_connect: tuple[str, ...] = ()) -> None:
        """robot-core, then the server, then wait until the robot is online via the API."""
        self.start_core()
        self.start_server(also_connect)
        self.wait_online()

    def start_core(self) -> StackProcess:
        o = self.options
        args = [
            "-m", "robot_core.bus.node", "--listen", self.endpoint, "--hardware", o.hardware,
            "--scene", o.scene, "--robot-id", o.robot_id,
            *([] if o.camera else ["--no-camera"]),
            *(["--seed", str(o.seed)] if o.seed is not None else []),
            *(["--config", str(o.config)] if o.config is not None else []),
            *(["--trace-commands", str(o.trace_commands)] if o.trace_commands else []),
            *(["--sim-camera", o.sim_camera] if o.sim_camera else []),
        ]  # fmt: skip
        self.core = spawn("core", args, self.log_dir, o.cwd, o.python)
        return self.core

    def start_server(
        self, also_connect: tuple[str, ...] = (), timeout_s: float = SERVER_TIMEOUT_S
    ) -> StackProcess:
        """Start the server connected to robot-core (and to ``also_connect``, e.g. a test's
        own listening session: Zenoh peers do not forward each other's messages); returns
        once it answers ``/api/info``."""
        o = self.options
        extra = [arg for endpoint in also_connect for arg in ("--connect", endpoint)]
        args = [
            "-m", "hexapod.server", "--connect", self.endpoint, *extra, "--host", LOOPBACK,
            "--port", str(self.ports.http), "--viser-port", str(self.ports.viser),
            *(["--config", str(o.config)] if o.config is not None else []),
            *(["--token", o.token] if o.token is not None else []),
        ]  # fmt: skip
        self.server = spawn("server", args, self.log_dir, o.cwd, o.python)
        wait_for(self._server_up, timeout_s, "the server to answer /api/info", poll_s=0.05)
        return self.server

    def _check_alive(self, *parts: StackProcess | None) -> None:
        for part in parts:
            if part is not None and not part.alive():
                raise StackError(
                    f"{part.name} exited with status {part.popen.returncode}:\n{part.log()}"
                )

    def _server_up(self) -> bool:
        self._check_alive(self.server)
        try:
            return self.get_json("/api/info") is not None
        except StackError:
            return False

    def wait_online(self, timeout_s: float = ONLINE_TIMEOUT_S) -> None:
        """Until the API lists the robot and serves its state; raises if a part dies."""

        def ready() -> bool:
            self._check_alive(self.core, self.server)
            try:
                return self.robot_id in self.online() and self.state() is not None
            except StackError:
                return False

        wait_for(ready, timeout_s, f"robot {self.robot_id} online with a state", poll_s=0.05)

    # -- the API ----------------------------------------------------------------------------

    def request(
        self, method: str, path: str, body: object = None, timeout_s: float = 2.0
    ) -> tuple[int, Any]:
        """(status, decoded JSON body or None) of ``method url+path``; StackError when the
        server cannot be reached."""
        data = None if body is None else json.dumps(body).encode()
        headers = {"Content-Type": "application/json"} if data is not None else {}
        if self.options.token is not None:
            headers["Authorization"] = f"Bearer {self.options.token}"
        req = urllib.request.Request(self.url + path, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=timeout_s) as response:
                status, raw = int(response.status), response.read()
        except urllib.error.HTTPError as exc:
            status, raw = int(exc.code), exc.read()
        except (urllib.error.URLError, OSError) as exc:
            raise StackError(f"{method} {self.url + path}: {exc}") from exc
        try:
            return status, json.loads(raw) if raw else None
        except ValueError:
            return status, None

    def get_json(self, path: str) -> Any:
        """The JSON of a 200 answer to ``GET path``; None for any other status."""
        status, payload = self.request("GET", path)
        return payload if status == 200 else None

    def online(self) -> list[str]:
        """The robot ids the server lists as online."""
        payload = self.get_json("/api/robots")
        return [r["robot_id"] for r in payload["robots"]] if payload else []

    def state(self) -> dict[str, Any] | None:
        """The robot's latest state from the API, None while it has none."""
        payload = self.get_json(f"/api/robots/{self.robot_id}/state")
        return payload if isinstance(payload, dict) else None

    # -- stopping ---------------------------------------------------------------------------

    def stop(self, timeout_s: float = STOP_TIMEOUT_S, grace_s: float = 0.0) -> StopReport:
        """SIGINT the server, then robot-core; kill what does not exit (and grandchildren
        alive ``grace_s`` after their parent); check all are gone."""
        parts = [p for p in (self.server, self.core) if p is not None]
        codes = {p.name: p.stop(signal.SIGINT, timeout_s, grace_s) for p in parts}
        report = StopReport(
            exit_codes=codes,
            killed=tuple(p.name for p in parts if p.killed),
            leftovers=tuple(p.name for p in parts if p.left_behind),
            still_alive=tuple(p.name for p in parts if p.alive() or p.group_alive()),
        )
        if not report.clean:
            log.warning("stack did not stop cleanly: %s", report)
        return report

    def logs(self) -> str:
        return "\n".join(f"--- {p.name} ---\n{p.log()}" for p in self.processes())

    def __enter__(self) -> Stack:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()


@contextmanager
def running_stack(
    log_dir: Path,
    options: StackOptions | None = None,
    ports: StackPorts | None = None,
    also_connect: tuple[str, ...] = (),
) -> Iterator[Stack]:
    """A started stack (robot online via the API); both processes are stopped whatever
    happens. When starting fails, the error carries both logs."""
    stack = Stack(log_dir, options or StackOptions(), ports or StackPorts.free())
    try:
        try:
            stack.start(also_connect)
        except StackError as exc:
            raise StackError(f"{exc}\n{stack.logs()}") from exc
        yield stack
    finally:
        stack.stop()
