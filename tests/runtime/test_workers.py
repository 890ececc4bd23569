"""Executors: newest job only, results never go back in time, the same answers in every mode."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np
import pytest

from robot_core.mapping import PLANNING_GRID, CellState, PerceptionConfig
from robot_core.navigation.path_planner import PathPlannerCore, PlanJob, PlannerFactory
from robot_core.perception import BodyPose
from robot_core.perception.synthetic_depth import Box, render_depth
from robot_core.planning import NoPath, PlannerConfig
from robot_core.runtime.workers import (
    InlineExecutor,
    ProcessExecutor,
    ThreadExecutor,
    WorkerMode,
    make_executor,
)
from robot_core.runtime.world_model import WorldModel
from robot_core.runtime.world_worker import FrameJob, MapperCore, MapperFactory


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


@dataclass(frozen=True)
class Sleepy:
    def handle(self, job: float) -> float:
        time.sleep(job)
        return job


@dataclass(frozen=True)
class SleepyFactory:
    def __call__(self) -> Sleepy:
        return Sleepy()


def test_closing_a_process_worker_with_a_job_in_flight_is_quick() -> None:
    ex = ProcessExecutor(SleepyFactory(), "test-sleepy")
    ex.submit(0.0)
    assert ex.wait_idle(30.0)  # the child is up
    ex.submit(60.0)  # a job that would take a minute
    time.sleep(0.2)
    t0 = time.monotonic()
    ex.close()
    assert time.monotonic() - t0 < 3.0
    assert not ex._process.is_alive()


@dataclass(frozen=True)
class Picky:
    """Fails on negative jobs (a bad input), answers the others."""

    def handle(self, job: int) -> int:
        if job < 0:
            raise ValueError(f"negative job {job}")
        return job + 1


@dataclass(frozen=True)
class PickyFactory:
    def __call__(self) -> Picky:
        return Picky()


@pytest.mark.parametrize("mode", [WorkerMode.THREAD, WorkerMode.PROCESS])
def test_a_failed_job_is_counted_and_the_worker_keeps_serving(mode: WorkerMode) -> None:
    ex = make_executor(mode, PickyFactory(), f"test-picky-{mode.value}")
    try:
        ex.submit(1)
        assert ex.wait_idle(30.0)
        ex.submit(-1)
        deadline = time.monotonic() + 10.0
        while ex.stats.failed == 0 and time.monotonic() < deadline:
            time.sleep(0.001)
        assert ex.stats.failed == 1
        ex.submit(5)
        assert ex.wait_idle(10.0)  # the failure did not end the worker
        done = ex.latest()
        assert done is not None and done.result == 6 and ex.stats.handled == 2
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


# --- the world model's mapping worker ----------------------------------------------------------

BOX = Box((1.825, 0.325, 0.15), (0.1, 0.1, 0.15))


def _frame_jobs(epoch: int, n: int) -> list[FrameJob]:
    config = PerceptionConfig()
    cam = config.camera
    jobs = []
    for k in range(n):
        pose = BodyPose(x_m=0.05 * k)
        depth = render_depth(cam, pose.T_world_body() @ cam.T_body_camera(), (BOX,))
        jobs.append(FrameJob(epoch, depth, pose, stamp_s=0.1 * k))
    return jobs


@pytest.mark.parametrize("mode", [WorkerMode.THREAD, WorkerMode.PROCESS])
def test_mapping_worker_snapshot_matches_inline(mode: WorkerMode) -> None:
    jobs = _frame_jobs(0, 3)
    inline = MapperCore(PerceptionConfig(), seed=3)
    for job in jobs:
        expected = inline.handle(job)
    ex = make_executor(mode, MapperFactory(PerceptionConfig(), seed=3), "test-map")
    try:
        for job in jobs:  # one at a time, so none is dropped
            ex.submit(job)
            assert ex.wait_idle(30.0)
        done = ex.latest()
        assert done is not None
        got = done.result
        assert got.frames == expected.frames == 3
        assert np.array_equal(got.planning, expected.planning)
        assert np.array_equal(got.occupancy, expected.occupancy)
        assert (got.occupancy == CellState.OCCUPIED).any()
        assert not got.planning.flags.writeable  # immutable snapshot
    finally:
        ex.close()


def test_world_model_drops_stale_frames_and_reads_without_waiting() -> None:
    world = WorldModel(workers=WorkerMode.THREAD)
    gate = threading.Event()
    core = world.executor.core  # type: ignore[attr-defined]
    original = core.handle

    def slow(job: FrameJob) -> object:
        gate.wait(5.0)
        return original(job)

    core.handle = slow
    try:
        jobs = _frame_jobs(0, 4)
        world.executor.submit(jobs[0])
        deadline = time.monotonic() + 5
        while world.executor.busy and time.monotonic() < deadline:
            time.sleep(0.001)  # the worker took the first frame and is busy with it
        t0 = time.perf_counter()
        for job in jobs[1:]:
            world.executor.submit(job)
            world.refresh()
            assert world.planning_map() is not None  # answers from the old snapshot
        assert time.perf_counter() - t0 < 0.1, "the tick side must never wait for the mapper"
        assert world.version == 0
        gate.set()
        assert world.executor.wait_idle(30.0)
        assert world.refresh() and world.version == 1
        # the first job was taken at once, the next two replaced by the fourth
        assert world.executor.stats.dropped == 2
        assert world.frames == 2
    finally:
        gate.set()
        world.close()


def test_a_reset_discards_snapshots_of_the_old_map() -> None:
    world = WorldModel(workers=WorkerMode.THREAD)
    try:
        world.executor.submit(_frame_jobs(world.epoch, 1)[0])
        assert world.executor.wait_idle(30.0)
        world.reset()  # the worker's answer is from before the reset
        assert not world.refresh()
        assert not (world.occupancy_states() == CellState.OCCUPIED).any()
    finally:
        world.close()


def test_robot_core_maps_and_plans_through_the_workers() -> None:
    """Mode 5 on the sim with both workers on: the map fills and paths come back."""
    import dataclasses

    from robot_core.config import RobotConfig, WorkersConfig, with_ideal_sensors
    from robot_core.hardware import create_hardware
    from robot_core.messages import GoalCommand, Mode, ModeCommand
    from robot_core.runtime.core import RobotCore

    # Ideal sensors: this tests the workers; with the sim's default sensor noise a standing
    # robot's map marks (1.0, -0.5) as margin within 2 s (a mapping matter, seen without
    # workers too), and the goal would be refused as lethal.
    config = dataclasses.replace(
        with_ideal_sensors(RobotConfig()),
        workers=WorkersConfig(mapping="thread", planning="process"),
    )
    core = RobotCore(config, create_hardware("sim", config, scene="room", camera=True))
    try:
        core.reset(seed=0)
        core.submit(ModeCommand(mode=int(Mode.PLANNING)))
        core.submit(GoalCommand(x_m=1.0, y_m=-0.5))
        world = core.world
        assert world is not None
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and not (
            core.navigator.replans >= 2 and world.version >= 3 and world.frames >= 3
        ):
            core.tick()
            time.sleep(0.005)  # give the workers the CPU a real-time loop would leave them
        assert world.version >= 3 and world.frames >= 3
        assert core.navigator.replans >= 2 and len(core.navigator.path_xy) >= 2
    finally:
        core.close()
