"""The navigator's planning step as a worker core: plan request in, path (or ``NoPath``) out.

:class:`PathPlannerCore` holds the incremental D* Lite planner between requests, feeds it
each request's whole planning map (``update_map`` finds the changed cells, as thesis 3.12's
replanning does), plans and shortens the path (any-angle). It is pure: the navigator runs it
in its own step by default (:class:`InlinePlanPort`), and robot-core's runtime can run it in
a thread or a process behind the same :class:`PlanPort` shape (``submit`` / ``latest``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from robot_core.mapping import PLANNING_GRID
from robot_core.planning import DStarLitePlanner, NoPath, PathFound, PlannerConfig, shorten_path

Cell = tuple[int, int]
XY = tuple[float, float]


@dataclass(frozen=True)
class PlanJob:
    """Plan from ``start`` to ``goal`` (planning cells) on ``plan`` (read-only uint8 map)."""

    goal_epoch: int
    """Which goal this request is for: results for an older goal are ignored."""
    start: Cell
    goal: Cell
    start_xy_m: XY
    goal_xy_m: XY
    plan: npt.NDArray[np.uint8]
    map_version: int


@dataclass(frozen=True)
class PlanOutcome:
    goal_epoch: int
    map_version: int
    result: tuple[XY, ...] | NoPath
    """The shortened path in world metres (start and goal points exact), or why none."""
    compute_s: float


class PathPlannerCore:
    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.planner = DStarLitePlanner(config or PlannerConfig())
        self._has_map = False

    def handle(self, job: PlanJob) -> PlanOutcome:
        started = time.perf_counter()
        if not self._has_map:
            self.planner.set_map(job.plan)
            self._has_map = True
        else:
            self.planner.update_map(job.plan)
        result = self.planner.plan(job.start, job.goal)
        if isinstance(result, NoPath):
            path: tuple[XY, ...] | NoPath = result
        else:
            assert isinstance(result, PathFound)
            cells = shorten_path(list(result.cells), self._shortcut_mask(result.cells))
            points = [tuple(p) for p in PLANNING_GRID.cell_to_world(np.array(cells)).tolist()]
            points[0] = job.start_xy_m
            points[-1] = job.goal_xy_m
            path = tuple((float(x), float(y)) for x, y in points)
        return PlanOutcome(job.goal_epoch, job.map_version, path, time.perf_counter() - started)

    def _shortcut_mask(self, path: tuple[Cell, ...]) -> npt.NDArray[np.bool_]:
        """Cells a shortcut may cross: traversable and cheap, plus the grid path's own."""
        graph = self.planner.graph
        assert graph is not None
        mask = graph.mask & (graph.penalty <= self.planner.config.shortcut_max_cost)
        rows, cols = zip(*path, strict=True)
        mask[list(rows), list(cols)] = True
        return np.asarray(mask)


@dataclass(frozen=True)
class PlannerFactory:
    """Picklable recipe for a :class:`PathPlannerCore` (for a process worker)."""

    config: PlannerConfig

    def __call__(self) -> PathPlannerCore:
        return PathPlannerCore(self.config)


class PlanDone(Protocol):
    @property
    def seq(self) -> int: ...

    @property
    def result(self) -> PlanOutcome: ...


class PlanPort(Protocol):
    """Where the navigator's plan requests go: ``submit`` never waits; ``latest`` is the
    newest answer (with the sequence number ``submit`` returned for its request)."""

    def submit(self, job: PlanJob) -> int: ...

    def latest(self) -> PlanDone | None: ...


@dataclass(frozen=True)
class _Answer:
    seq: int
    result: PlanOutcome


class InlinePlanPort:
    """Plans at once, in ``submit`` (the navigator's default; deterministic)."""

    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.core = PathPlannerCore(config)
        self._seq = 0
        self._latest: _Answer | None = None

    def submit(self, job: PlanJob) -> int:
        self._seq += 1
        self._latest = _Answer(self._seq, self.core.handle(job))
        return self._seq

    def latest(self) -> _Answer | None:
        return self._latest


__all__ = [
    "InlinePlanPort",
    "PathPlannerCore",
    "PlanDone",
    "PlanJob",
    "PlanOutcome",
    "PlanPort",
    "PlannerFactory",
]
