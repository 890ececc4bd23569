"""hexapod.stack: the shipped process manager starts, waits, stops and checks what is gone."""

from __future__ import annotations

import signal
import socket
from pathlib import Path

import pytest

from hexapod.stack import Stack, StackError, StackOptions, spawn
from tests.processes import REPO, wait_for

pytestmark = pytest.mark.processes


def _listening(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        return sock.connect_ex(("127.0.0.1", port)) == 0


def test_stack_comes_online_via_the_api_and_stops_cleanly_on_sigint(tmp_path: Path) -> None:
    stack = Stack(tmp_path, StackOptions(hardware="fake", cwd=REPO))
    try:
        stack.start()
        state = stack.state()
        assert state is not None and state["robot_id"] == "hexapod"
        assert stack.online() == ["hexapod"]
        assert stack.get_json("/api/robots/ghost/state") is None  # a 404 is "no answer"
        assert _listening(stack.ports.http)
    finally:
        report = stack.stop()
    assert report.clean, (report, stack.logs())
    assert report.exit_codes == {"server": 0, "core": 0}
    assert stack.core is not None and stack.server is not None
    assert not stack.core.group_alive() and not stack.server.group_alive()
    wait_for(lambda: not _listening(stack.ports.http), 2.0, "the HTTP port to be released")


def test_a_part_that_dies_while_starting_raises_with_its_log(tmp_path: Path) -> None:
    stack = Stack(tmp_path, StackOptions(hardware="no-such-backend", cwd=REPO))
    try:
        with pytest.raises(StackError, match="core exited with status 2") as caught:
            stack.start()
        assert "no-such-backend" in str(caught.value)
    finally:
        report = stack.stop()
    assert not report.still_alive


DEFAULT_SIGINT = "import signal, time; signal.signal(signal.SIGINT, signal.default_int_handler); "
"""Children that must exit on SIGINT say so: a test run started in the background (``nohup …
&`` from a script) has SIGINT ignored, and a child inherits that (robot-core, the server and
the launcher install their own handlers)."""


def test_stop_kills_a_process_that_ignores_sigint_and_says_so(tmp_path: Path) -> None:
    stubborn = spawn(
        "stubborn",
        ["-c", "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
               "print('ready', flush=True); time.sleep(60)"],
        tmp_path,
    )  # fmt: skip
    wait_for(lambda: "ready" in stubborn.log(), 10.0, "the child to start")
    assert stubborn.stop(signal.SIGINT, timeout_s=0.3) == -signal.SIGKILL
    assert stubborn.killed and not stubborn.group_alive()
    # Control: a process that does exit on SIGINT is not reported as killed.
    polite = spawn("polite", ["-c", DEFAULT_SIGINT + "print('ready', flush=True); time.sleep(60)"],
                   tmp_path)  # fmt: skip
    wait_for(lambda: "ready" in polite.log(), 10.0, "the child to start")
    assert polite.stop(signal.SIGINT, timeout_s=5.0) != -signal.SIGKILL
    assert not polite.killed and not polite.left_behind


def test_stop_finds_and_kills_a_grandchild_left_behind(tmp_path: Path) -> None:
    parent = spawn(
        "parent",
        ["-c", DEFAULT_SIGINT + "import subprocess, sys; "
               "subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)']); "
               "print('ready', flush=True); time.sleep(60)"],
        tmp_path,
    )  # fmt: skip
    wait_for(lambda: "ready" in parent.log(), 10.0, "the child to start")
    parent.stop(signal.SIGINT, timeout_s=5.0)
    assert parent.left_behind and not parent.killed
    assert not parent.group_alive()
