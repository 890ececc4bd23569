"""hexapod demo with a port already in use: one clear line naming the port and the option."""

from __future__ import annotations

import socket
import subprocess
import sys
from collections.abc import Iterator

import pytest

from hexapod.stack import free_port
from tests.processes import REPO


@pytest.fixture
def held() -> Iterator[int]:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        yield int(sock.getsockname()[1])


@pytest.mark.parametrize("option", ["--port", "--viser-port", "--zenoh-port"])
def test_demo_on_a_busy_port_says_which_and_how_to_pick_another(held: int, option: str) -> None:
    ports = {"--port": free_port(), "--viser-port": free_port(), "--zenoh-port": free_port()}
    ports[option] = held
    argv = [arg for name, port in ports.items() for arg in (name, str(port))]
    result = subprocess.run(
        [sys.executable, "-m", "hexapod", "demo", *argv],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    output = result.stdout + result.stderr
    assert result.returncode == 2, output
    assert f"port {held}" in output and f"{option} PORT" in output and "in use by pid" in output
    assert "Traceback" not in output
    assert "robot-core" not in output  # nothing was started
