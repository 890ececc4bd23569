"""Processes come and go: the other side notices, nothing hangs, Ctrl-C stops everything."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import httpx
import pytest

from tests.processes import Stack, free_port, running_stack, spawn, wait_for

pytestmark = pytest.mark.processes


def test_server_restart_sees_the_running_robot_again_and_core_exits_cleanly(log_dir: Path) -> None:
    with running_stack(log_dir) as stack:
        assert stack.server is not None and stack.core is not None
        seq_before = stack.state()["seq"]  # type: ignore[index]
        stack.server.stop(signal.SIGKILL)
        # robot-core keeps running without any console.
        assert stack.core.alive()
        stack.start_server()
        up = time.monotonic()
        stack.wait_online(timeout_s=2.0)
        seen_after_s = time.monotonic() - up
        assert seen_after_s <= 2.0
        state = stack.state()
        assert state is not None and state["seq"] > seq_before
        # SIGTERM: both exit on their own (no hung Zenoh thread), fast and with status 0.
        for proc in (stack.server, stack.core):
            started = time.monotonic()
            assert proc.stop(signal.SIGTERM, timeout_s=5.0) == 0, proc.log()
            assert time.monotonic() - started < 2.0, f"{proc.name} took too long to stop"
        assert "stopped" in stack.core.log()


def test_killed_robot_core_shows_offline_within_two_seconds(log_dir: Path) -> None:
    with running_stack(log_dir) as stack:
        assert stack.core is not None
        stack.core.stop(signal.SIGKILL)
        killed = time.monotonic()
        wait_for(lambda: stack.robot_id not in stack.online(), 2.0, "the robot to go offline")
        assert time.monotonic() - killed <= 2.0
        assert stack.post("teleop", {"forward_m_s": 0.1}).status_code == 404


def test_core_exits_cleanly_on_sigint(log_dir: Path) -> None:
    stack = Stack.make(log_dir, hardware="sim")
    core = stack.start_core()
    try:
        wait_for(
            lambda: "running on" in core.log() or not core.alive(), 20.0, "robot-core to start"
        )
        started = time.monotonic()
        assert core.stop(signal.SIGINT, timeout_s=5.0) == 0, core.log()
        assert time.monotonic() - started < 2.0
    finally:
        core.stop(signal.SIGKILL)


def test_demo_prints_the_url_and_stops_everything_within_two_seconds(log_dir: Path) -> None:
    http_port, viser_port, zenoh_port = free_port(), free_port(), free_port()
    demo = spawn(
        "demo",
        ["-m", "hexapod.cli", "demo", "--port", str(http_port), "--viser-port", str(viser_port),
         "--zenoh-port", str(zenoh_port)],
        log_dir,
    )  # fmt: skip
    try:
        url = f"http://127.0.0.1:{http_port}/"
        wait_for(
            lambda: f"remote ready: {url}" in demo.log() or not demo.alive(), 30.0, "the demo's URL"
        )
        assert demo.alive(), demo.log()
        wait_for(
            lambda: httpx.get(f"{url}api/robots", timeout=2).json()["robots"],
            10.0,
            "the robot online",
        )
        assert httpx.get(url, timeout=2).status_code == 200
        started = time.monotonic()
        assert demo.stop(signal.SIGINT, timeout_s=5.0) == 0, demo.log()
        assert time.monotonic() - started < 2.0, "the demo took too long to stop"
        # Both parts are gone: nothing listens on their ports.
        for port in (http_port, zenoh_port):
            wait_for(lambda p=port: _port_free(p), 2.0, f"port {port} to be released")
    finally:
        demo.stop()  # SIGTERM first, so the launcher can stop its children


def _port_free(port: int) -> bool:
    """Nobody listens on ``port`` any more (a connection is refused)."""
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        return sock.connect_ex(("127.0.0.1", port)) != 0
