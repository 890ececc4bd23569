"""The scenario runs of ``test_scenario_seeds.py``, started in the background when the session
is collected (see ``conftest.py`` here).

They are the suite's one large CPU job (every scenario and its controls on the CI seeds:
≈ 14 CPU-minutes), while most of the rest waits on real time: the real-process and browser
tests keep the two cores ≈ 40-60 % busy (measured on 2026-12-25). The pool's workers run at
the lowest priority (niceness 19), so the scheduler gives the cores to every other test first
and the runs take only what is left; their results do not depend on when they ran, since a
scenario runs on simulated time. Their tests run last and wait for whatever is not done yet.
"""

from __future__ import annotations

import multiprocessing
import threading
from collections.abc import Sequence
from typing import Any

import pytest

from hexapod.scenarios.seeds import run_jobs

NICENESS = 19


class BackgroundRuns:
    """``run_jobs(jobs)`` on a thread of its own, in a pool at ``NICENESS``."""

    def __init__(self, jobs: Sequence[tuple[str, int]]) -> None:
        self.jobs = list(jobs)
        self._result: dict[str, list[dict[str, Any]]] | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="scenario-runs", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._result = run_jobs(self.jobs, niceness=NICENESS)
        except BaseException as e:  # handed to the test that waits for the runs
            self._error = e

    def wait(self) -> dict[str, list[dict[str, Any]]]:
        self._thread.join()
        if self._error is not None:
            raise RuntimeError(f"the background scenario runs failed: {self._error!r}")
        assert self._result is not None
        return self._result

    def stop(self) -> None:
        """End runs still going (a session cut short): kill the pool's workers, so that the
        interpreter's exit does not wait for them. Their thread then ends on the broken pool."""
        if not self._thread.is_alive():
            return
        for child in multiprocessing.active_children():
            child.kill()
        self._thread.join(timeout=10.0)


BACKGROUND_RUNS = pytest.StashKey[BackgroundRuns]()
