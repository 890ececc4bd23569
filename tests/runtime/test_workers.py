"""Executors: newest job only, results never go back in time, the same answers in every mode."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np
import pytest

from robot_core.mapping import PLANNING_GRID
from robot_core.navigation.path_planner import PathPlannerCore, PlanJob, PlannerFactory
from robot_core.planning import NoPath, PlannerConfig
from robot_core.runtime.workers import (
    InlineExecutor,
    ProcessExecutor,
    ThreadExecutor,
    WorkerMode,
    make_executor,
)


class Gated:
    """A core whose ``handle`` blocks until the test opens the gate (to make jobs pile up)."""

    def __init__(self) -> None:
        self.gate = threading.Event()
        self.seen: list[int] = []

    def handle(self, job: int) -> int:
        self.gate.wait(5.0)
        self.seen.append(job)
        return job * 10


@dataclass(frozen=True)
class Square:
    def handle(self, job: int) -> int:
        return job * job


@dataclass(frozen=True)
class SquareFactory:
    def __call__(self) -> Square:
        return Square()


def test_inline_answers_at_once() -> None:
    ex = InlineExecutor(Square())
    seq = ex.submit(7)
    done = ex.latest()
    assert done is not None and done.seq == seq and done.result == 49
    assert ex.stats.dropped == 0


def test_thread_drops_stale_jobs_and_keeps_the_newest() -> None:
    core = Gated()
    ex = ThreadExecutor(core, "test")
    try:
        ex.submit(1)  # the worker takes this one and blocks in handle
        deadline = time.monotonic() + 5
        while ex.busy and time.monotonic() < deadline:
            time.sleep(0.001)
        t0 = time.perf_counter()
        for job in (2, 3, 4):
            ex.submit(job)  # 2 and 3 are replaced before the worker is free
        assert time.perf_counter() - t0 < 0.05, "submit must never wait for the worker"
        core.gate.set()
        assert ex.wait_idle(5.0)
        assert core.seen == [1, 4]
        assert ex.stats.dropped == 2
        done = ex.latest()
        assert done is not None and done.result == 40
    finally:
        core.gate.set()
        ex.close()


def test_process_worker_gives_the_same_answer() -> None:
    ex = ProcessExecutor(SquareFactory(), "test-square")
    try:
        ex.submit(12)
        assert ex.wait_idle(30.0)
        done = ex.latest()
        assert done is not None and done.result == 144 and done.latency_s >= 0.0
    finally:
        ex.close()


def _plan_job(plan: np.ndarray, epoch: int = 1) -> PlanJob:
    start, goal = (100, 100), (130, 112)
    xy = PLANNING_GRID.cell_to_world(np.array([start, goal]))
    return PlanJob(
        goal_epoch=epoch,
        start=start,
        goal=goal,
        start_xy_m=(float(xy[0, 0]), float(xy[0, 1])),
        goal_xy_m=(float(xy[1, 0]), float(xy[1, 1])),
        plan=plan,
        map_version=1,
    )


@pytest.mark.parametrize("mode", [WorkerMode.THREAD, WorkerMode.PROCESS])
def test_planner_worker_matches_inline(mode: WorkerMode) -> None:
    plan = np.zeros((200, 200), dtype=np.uint8)
    plan[115, 90:110] = 254  # a wall across the straight line
    expected = PathPlannerCore(PlannerConfig()).handle(_plan_job(plan))
    ex = make_executor(mode, PlannerFactory(PlannerConfig()), "test-planner")
    try:
        ex.submit(_plan_job(plan))
        assert ex.wait_idle(30.0)
        done = ex.latest()
        assert done is not None
        assert done.result.result == expected.result
        assert not isinstance(expected.result, NoPath) and len(expected.result) >= 2
    finally:
        ex.close()
