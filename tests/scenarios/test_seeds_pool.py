"""The seed runs' pool at a lower priority (the suite's background runs: background.py)."""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from hexapod.scenarios.seeds import _lower_priority


def _priority() -> tuple[int, str, int]:
    autogroup = Path("/proc/self/autogroup")
    group = autogroup.read_text().strip() if autogroup.exists() else ""
    return os.nice(0), group, os.getsid(0)


def _worker_priority(niceness: int) -> tuple[int, str, int]:
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        1, mp_context=ctx, initializer=_lower_priority, initargs=(niceness,)
    ) as pool:
        return pool.submit(_priority).result(timeout=60)


@pytest.mark.skipif(sys.platform != "linux", reason="autogroups and setsid are Linux's")
def test_a_low_priority_worker_runs_niced_in_a_session_and_autogroup_of_its_own() -> None:
    nice, group, session = _worker_priority(19)
    assert nice == 19
    assert session != os.getsid(0), "the worker shares this session's autogroup"
    if group:  # the kernel schedules by autogroup
        assert group.endswith("nice 19"), group


def test_control_a_normal_worker_keeps_this_priority_and_session() -> None:
    nice, _, session = _worker_priority(0)
    assert nice == os.nice(0)
    assert session == os.getsid(0)
