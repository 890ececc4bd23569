"""Real robot-core and server processes for integration tests, always cleaned up.

Ports are chosen free at test time (bind port 0 on loopback); everything runs on loopback.
Waiting is on conditions with timeouts, never bare sleeps.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import httpx

REPO = Path(__file__).resolve().parent.parent
T = TypeVar("T")


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def wait_for(
    condition: Callable[[], T | None], timeout_s: float, what: str, poll_s: float = 0.02
) -> T:
    """The first truthy value of ``condition()``; AssertionError naming ``what`` on timeout."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(poll_s)


@dataclass
class Proc:
    """A child process whose output goes to a log file (shown when a test fails)."""

    name: str
    popen: subprocess.Popen[bytes]
    log_path: Path

    def alive(self) -> bool:
        return self.popen.poll() is None

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def stop(self, sig: int = signal.SIGTERM, timeout_s: float = 5.0) -> int:
        """Signal the process and wait; SIGKILL if it does not exit in ``timeout_s``."""
        if self.alive():
            self.popen.send_signal(sig)
            try:
                self.popen.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
        return int(self.popen.returncode)


def spawn(name: str, args: list[str], log_dir: Path) -> Proc:
    log_path = log_dir / f"{name}-{time.monotonic_ns()}.log"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    with open(log_path, "wb") as log:
        popen = subprocess.Popen(
            [sys.executable, *args], cwd=REPO, stdout=log, stderr=subprocess.STDOUT, env=env
        )
    return Proc(name, popen, log_path)


@dataclass
class Stack:
    """robot-core and the server as two processes talking over Zenoh on loopback."""

    log_dir: Path
    robot_id: str = "hexapod"
    hardware: str = "sim"
    scene: str = "room"
    camera: bool = True
    zenoh_port: int = field(default_factory=free_port)
    http_port: int = field(default_factory=free_port)
    viser_port: int = field(default_factory=free_port)
    core: Proc | None = None
    server: Proc | None = None
    http: httpx.Client = field(default_factory=lambda: httpx.Client(timeout=2.0))
    """One keep-alive client (a new httpx client per request costs ~0.1 s of SSL setup)."""

    @property
    def endpoint(self) -> str:
        return f"tcp/127.0.0.1:{self.zenoh_port}"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.http_port}"

    def start_core(self) -> Proc:
        self.core = spawn(
            "core",
            ["-m", "robot_core.bus.node", "--listen", self.endpoint, "--hardware", self.hardware,
             "--scene", self.scene, "--robot-id", self.robot_id,
             *([] if self.camera else ["--no-camera"])],
            self.log_dir,
        )  # fmt: skip
        return self.core

    def start_server(self, also_connect: tuple[str, ...] = ()) -> Proc:
        """Start the server connected to robot-core (and to ``also_connect``, e.g. a test's
        own listening session: Zenoh peers do not forward each other's messages)."""
        extra = [arg for endpoint in also_connect for arg in ("--connect", endpoint)]
        self.server = spawn(
            "server",
            ["-m", "server", "--connect", self.endpoint, *extra, "--port", str(self.http_port),
             "--viser-port", str(self.viser_port)],
            self.log_dir,
        )  # fmt: skip
        wait_for(self._server_up, 20.0, "the server to answer")
        return self.server

    def _server_up(self) -> bool:
        if self.server is not None and not self.server.alive():
            raise AssertionError(f"server exited:\n{self.server.log()}")
        try:
            return self.http.get(f"{self.url}/api/info", timeout=0.5).status_code == 200
        except httpx.HTTPError:
            return False

    def online(self) -> list[str]:
        return [r["robot_id"] for r in self.http.get(f"{self.url}/api/robots").json()["robots"]]

    def wait_online(self, timeout_s: float = 20.0) -> None:
        def ready() -> bool:
            if self.core is not None and not self.core.alive():
                raise AssertionError(f"robot-core exited:\n{self.core.log()}")
            return self.robot_id in self.online() and self.state() is not None

        wait_for(ready, timeout_s, f"robot {self.robot_id} online with state")

    def state(self) -> dict[str, Any] | None:
        response = self.http.get(f"{self.url}/api/robots/{self.robot_id}/state")
        return response.json() if response.status_code == 200 else None

    def post(self, path: str, body: object = None) -> httpx.Response:
        return self.http.post(f"{self.url}/api/robots/{self.robot_id}/{path}", json=body)

    def get(self, path: str) -> httpx.Response:
        return self.http.get(f"{self.url}/api/robots/{self.robot_id}/{path}")

    def delete(self, path: str) -> httpx.Response:
        return self.http.delete(f"{self.url}/api/robots/{self.robot_id}/{path}")

    def stop(self) -> None:
        for proc in (self.server, self.core):
            if proc is not None:
                proc.stop()
        self.http.close()

    def logs(self) -> str:
        return "\n".join(f"--- {p.name} ---\n{p.log()}" for p in (self.core, self.server) if p)


@contextmanager
def running_stack(
    log_dir: Path, also_connect: tuple[str, ...] = (), **kwargs: Any
) -> Iterator[Stack]:
    """A started stack (robot online); both processes are stopped whatever happens."""
    stack = Stack(log_dir, **kwargs)
    try:
        stack.start_core()
        stack.start_server(also_connect)
        stack.wait_online()
        yield stack
    except BaseException:
        print(stack.logs())
        raise
    finally:
        stack.stop()
