"""The pytest plugin as a user's project meets it: a test file in a fresh directory, run by
``python -m pytest`` (the plugin comes from the installed entry point, nothing else)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.processes

USER_TESTS = """
import json, os
from pathlib import Path

import pytest

pytestmark = pytest.mark.hexapod(hardware="fake", camera=False)
PIDS = Path(os.environ["PIDS_FILE"])


def _note(stack):
    pids = json.loads(PIDS.read_text()) if PIDS.exists() else []
    PIDS.write_text(json.dumps(pids + [p.pid for p in stack.processes()]))


def test_shared_one(hexapod_stack, robot):
    _note(hexapod_stack)
    assert robot.state().robot_id == "hexapod"


def test_shared_two_fails_with_logs(hexapod_stack, robot):
    _note(hexapod_stack)
    robot.mode("L5")
    assert robot.state().mode == 99, "a failing user test"


def test_sim_only_call_skips(request, robot):
    _note(request.getfixturevalue("hexapod_stack"))  # robot alone: the same shared stack
    robot.sim.drop_box(1.0, 0.0)


def _gone(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.mark.hexapod(hardware="fake", camera=False, fresh=True)
def test_fresh(hexapod_stack, robot):
    shared = json.loads(PIDS.read_text())
    # The shared stack stopped when the next test (this one) did not ask for it.
    assert all(_gone(pid) for pid in shared), shared
    _note(hexapod_stack)


@pytest.mark.hexapod(colour="red")
def test_bad_marker(robot):
    pass
"""


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_plugin_fixtures_logs_skips_and_teardown_leaves_nothing(tmp_path: Path) -> None:
    (tmp_path / "test_user.py").write_text(textwrap.dedent(USER_TESTS))
    pids_file = tmp_path / "pids.json"
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rA", "-p", "no:cacheprovider", "test_user.py"],
        cwd=tmp_path,
        env={**os.environ, "PIDS_FILE": str(pids_file)},
        capture_output=True,
        text=True,
        timeout=240,
    )
    out = run.stdout + run.stderr
    assert "1 failed, 2 passed, 1 skipped, 1 error" in out, out
    assert "PASSED test_user.py::test_shared_one" in out
    assert "PASSED test_user.py::test_fresh" in out
    # The failing test's report carries the log lines written while it ran.
    assert "hexapod core log" in out and "event mode: mode 2" in out, out
    assert "SKIPPED" in out and "has no simulator" in out, out
    assert "unknown @pytest.mark.hexapod argument(s) ['colour']" in out, out
    pids = json.loads(pids_file.read_text())
    # Three shared tests on one stack (the same two pids), the fresh test on its own.
    assert len(pids) == 8 and len(set(pids)) == 4, pids
    assert all(_gone(pid) for pid in pids), [p for p in pids if not _gone(p)]
