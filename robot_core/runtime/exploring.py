"""Mode 5's "map the room" in robot-core's runtime: the frontiers looked for off the tick (in
the planning worker's kind of executor) and their goals handed to the navigator.

:class:`~robot_core.navigation.explore.Exploration` decides; this module feeds it: every
``explore.rescan_s`` of robot time, and whenever the navigator has reached the frontier or
found no path to it, the occupancy states and the planning map go to the scanner; its answer
(a later tick with a thread or process worker, at once inline) goes to the exploration, and a
new frontier becomes the navigator's goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.config import ExploreConfig
from robot_core.errors import InvalidCommand
from robot_core.navigation import Navigator, NavState
from robot_core.navigation.explore import Exploration, FrontierScan, scan_frontiers
from robot_core.runtime.workers import Executor, WorkerMode, make_executor
from robot_core.runtime.world_model import WorldModel


@dataclass(frozen=True)
class ScanJob:
    states: npt.NDArray[np.uint8]
    plan: npt.NDArray[np.uint8]
    xy_m: tuple[float, float]
    min_cells: int
    min_distance_m: float
    max_cost: int


class FrontierScanner:
    """The worker's core: one scan of the map for frontiers."""

    def handle(self, job: ScanJob) -> FrontierScan:
        return scan_frontiers(
            job.states, job.plan, job.xy_m, job.min_cells, job.min_distance_m, job.max_cost
        )


def _scanner() -> FrontierScanner:  # picklable (a process worker builds it there)
    return FrontierScanner()


@dataclass(frozen=True)
class _Pending:
    seq: int
    reached: bool
    no_path: bool


class ExploreRunner:
    """The exploration under way (or the last one, for its status), and its scans."""

    def __init__(self, config: ExploreConfig, worker_mode: WorkerMode) -> None:
        self.config = config
        self.worker_mode = worker_mode
        self.exploration: Exploration | None = None
        self._executor: Executor[ScanJob, FrontierScan] | None = None
        self._pending: _Pending | None = None
        self._last_scan_s = -math.inf
        self._looked = False

    @property
    def active(self) -> bool:
        return self.exploration is not None and not self.exploration.finished

    def start(self) -> None:
        self.exploration = Exploration(self.config)
        self._pending = None
        self._last_scan_s = -math.inf
        self._looked = False

    def stop(self) -> None:
        """Another goal, a mission, a cancel or a reset: the exploration is over."""
        self.exploration = None
        self._pending = None

    def close(self) -> None:
        if self._executor is not None:
            self._executor.close()
            self._executor = None

    def step(
        self,
        now_s: float,
        planning: bool,
        navigator: Navigator,
        world: WorldModel,
        xy: tuple[float, float],
    ) -> list[str]:
        """One tick: submit a scan when one is due, act on a scan's answer. Only in mode 5
        (``planning``) with a goal not paused. Returns the lines for the event log."""
        ex = self.exploration
        if ex is None or ex.finished or not planning or navigator.state is NavState.PAUSED:
            return []
        if not self._looked:
            # First a turn in place: the map then holds everything around the start beyond
            # the camera's near limit (a box beside the robot included) before a frontier is
            # chosen, rather than being met in the blind zone on the way to one.
            self._looked = True
            if self.config.look_around_first:
                navigator.look_around("map the room: looking around first")
                return []
        if navigator.state is NavState.RECOVERING:
            return []  # turning to look or backing off: the frontiers wait for it
        events: list[str] = []
        if self._pending is not None:
            done = self._executor.latest() if self._executor is not None else None
            if done is None or done.seq != self._pending.seq:
                return []
            pending, self._pending = self._pending, None
            step = ex.update(done.result, pending.reached, pending.no_path)
            if step.event:
                events.append(step.event)
            if step.goal_xy_m is not None:
                events.extend(self._set_goal(navigator, world, step.goal_xy_m))
            elif step.finished and navigator.state is not NavState.GOAL_REACHED:
                navigator.cancel()
            return events
        reached = navigator.state is NavState.GOAL_REACHED and ex.target is not None
        no_path = navigator.state is NavState.NO_PATH and ex.target is not None
        first = ex.target is None
        if first or reached or no_path or now_s - self._last_scan_s >= self.config.rescan_s:
            self._last_scan_s = now_s
            job = ScanJob(
                world.occupancy_states(),
                world.planning_map(),
                xy,
                self.config.min_frontier_cells,
                self.config.min_goal_distance_m,
                self.config.max_goal_cost,
            )
            seq = self._scan_executor().submit(job)
            self._pending = _Pending(seq, reached, no_path)
        return events

    def _set_goal(
        self, navigator: Navigator, world: WorldModel, goal: tuple[float, float]
    ) -> list[str]:
        assert self.exploration is not None
        try:
            navigator.set_goal(goal[0], goal[1], world.planning_map())
        except InvalidCommand as exc:  # the map changed under it: give it up, look again
            return [self.exploration.give_up(str(exc))]
        return [f"exploring: {self.exploration.detail}"]

    def _scan_executor(self) -> Executor[ScanJob, FrontierScan]:
        if self._executor is None:
            self._executor = make_executor(self.worker_mode, _scanner, "frontiers")
        return self._executor


__all__ = ["ExploreRunner", "FrontierScanner", "ScanJob"]
