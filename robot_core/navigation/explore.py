""" "Map the room" (issue 14, item 4): walk to the nearest reachable frontier until none is left.

A frontier is known free floor next to the unknown (Yamauchi 1997). :func:`frontiers` finds
them on the occupancy map, keeps those the robot can walk to on *known* floor (the planning
map's traversable cells connected to the robot's), and orders them nearest first.
:class:`Exploration` is the behaviour's bookkeeping, pure like :class:`~robot_core.navigation.
mission.Mission`: given the newest frontiers and the navigator's state it says where to go
next, which frontiers to give up on (no path, or reached and still unseen: the camera's blind
zone) and when the room is done. robot-core's runtime computes the frontiers off the tick (a
worker thread) and hands the goals to the navigator.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np
import numpy.typing as npt

from robot_core.config import ExploreConfig
from robot_core.mapping.costmap import MAX_COST
from robot_core.mapping.grid import OCCUPANCY_GRID, PLANNING_GRID, CellState
from robot_core.planning.cells import traversable_mask

XY = tuple[float, float]


@dataclass(frozen=True)
class Frontier:
    """One connected frontier: its size and the reachable planning cell to walk to."""

    cells: int
    """Occupancy cells on it (5 cm)."""
    goal_xy_m: XY
    distance_m: float
    """Straight-line distance from the robot to the goal."""


@dataclass(frozen=True)
class FrontierScan:
    """What one look at the map found: the frontiers, and how much floor is known."""

    frontiers: tuple[Frontier, ...]
    known_free_m2: float
    """Known free floor connected to the robot (what it has mapped of where it can walk)."""


def frontier_mask(states: npt.NDArray[np.uint8]) -> npt.NDArray[np.bool_]:
    """Occupancy cells that are FREE with an UNKNOWN 4-neighbour."""
    free = states == CellState.FREE
    unknown = (states == CellState.UNKNOWN).astype(np.uint8)
    kernel = np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], dtype=np.uint8)
    near_unknown = cv2.dilate(unknown, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0) > 0
    return np.asarray(free & near_unknown)


def reachable_mask(
    plan: npt.NDArray[np.uint8], start_xy_m: XY, search_cells: int = 3
) -> npt.NDArray[np.bool_]:
    """Planning cells the robot may be able to walk to: the 8-connected component of
    traversable cells (unknown ones included, as the planner takes them) that holds the robot's
    cell (or, when that cell is blocked — drift into a margin — the nearest traversable one
    within ``search_cells``), grown by one cell so that a frontier on its edge counts. Space
    walled off by seen obstacles is not in it; whether a path exists is the planner's to say."""
    passable = traversable_mask(plan, unknown_is_traversable=True).astype(np.uint8)
    _, labels = cv2.connectedComponents(passable, connectivity=8)
    (c,), _ = PLANNING_GRID.world_to_cell([start_xy_m])
    i, j = int(c[0]), int(c[1])
    n = PLANNING_GRID.size_cells
    window = labels[
        max(0, i - search_cells) : min(n, i + search_cells + 1),
        max(0, j - search_cells) : min(n, j + search_cells + 1),
    ]
    label = int(labels[i, j])
    if label == 0:
        ii, jj = np.nonzero(window)
        if ii.size == 0:
            return np.zeros((n, n), dtype=bool)
        k = int(np.argmin((ii - min(i, search_cells)) ** 2 + (jj - min(j, search_cells)) ** 2))
        label = int(window[ii[k], jj[k]])
    component = (labels == label).astype(np.uint8)
    return np.asarray(cv2.dilate(component, np.ones((3, 3), np.uint8)) > 0)


def scan_frontiers(
    states: npt.NDArray[np.uint8],
    plan: npt.NDArray[np.uint8],
    start_xy_m: XY,
    min_cells: int = 4,
    min_distance_m: float = 0.0,
    max_cost: int = MAX_COST,
) -> FrontierScan:
    """Reachable frontiers of at least ``min_cells`` occupancy cells, nearest first. Each one's
    goal is the centre of the planning cell of its reachable part nearest the robot, not
    nearer than ``min_distance_m`` and of at most ``max_cost`` (clear of seen obstacles); a
    frontier with no such cell is not listed."""
    reachable = reachable_mask(plan, start_xy_m)
    factor = round(PLANNING_GRID.resolution_m / OCCUPANCY_GRID.resolution_m)
    # Known free floor connected to the robot (the unknown cells link it, as they do for the
    # planner).
    known_free = np.repeat(np.repeat(reachable, factor, 0), factor, 1) & (states == CellState.FREE)
    known_m2 = float(known_free.sum()) * OCCUPANCY_GRID.resolution_m**2
    _, labels, stats, _ = cv2.connectedComponentsWithStats(
        frontier_mask(states).astype(np.uint8), connectivity=8
    )
    ix, iy = np.nonzero(labels)
    label = np.asarray(labels[ix, iy], dtype=np.intp)
    sizes = np.asarray(stats[:, cv2.CC_STAT_AREA], dtype=np.int64)
    pi, pj = ix // factor, iy // factor
    keep = (sizes[label] >= min_cells) & reachable[pi, pj] & (plan[pi, pj] <= max_cost)
    if not keep.any():
        return FrontierScan((), known_m2)
    label, pi, pj = label[keep], pi[keep], pj[keep]
    xy = PLANNING_GRID.cell_to_world(np.stack([pi, pj], axis=1))
    d = np.hypot(xy[:, 0] - start_xy_m[0], xy[:, 1] - start_xy_m[1])
    far = d >= min_distance_m
    if not far.any():
        return FrontierScan((), known_m2)
    label, xy, d = label[far], xy[far], d[far]
    order = np.lexsort((d, label))  # by label, nearest first within each
    first = order[np.r_[True, label[order][1:] != label[order][:-1]]]
    found = [
        Frontier(int(sizes[label[k]]), (float(xy[k, 0]), float(xy[k, 1])), float(d[k]))
        for k in first
    ]
    return FrontierScan(tuple(sorted(found, key=lambda f: f.distance_m)), known_m2)


def next_frontier(
    states: npt.NDArray[np.uint8],
    plan: npt.NDArray[np.uint8],
    start_xy_m: XY,
    min_cells: int = 4,
    min_distance_m: float = 0.0,
) -> Frontier | None:
    """The nearest reachable frontier, or None when the reachable floor is all known."""
    found = scan_frontiers(states, plan, start_xy_m, min_cells, min_distance_m).frontiers
    return found[0] if found else None


def known_share(states: npt.NDArray[np.uint8], reachable_truth: npt.NDArray[np.bool_]) -> float:
    """Share of the truly reachable floor (occupancy cells, a scenario's truth) now known."""
    total = int(reachable_truth.sum())
    if total == 0:
        return 1.0
    return float((reachable_truth & (states != CellState.UNKNOWN)).sum() / total)


@dataclass(frozen=True)
class ExploreStep:
    """What the exploration wants now: a new goal, or the end (``finished``), with a line
    for the event log when something changed."""

    goal_xy_m: XY | None = None
    finished: bool = False
    event: str = ""


@dataclass
class Exploration:
    config: ExploreConfig = field(default_factory=ExploreConfig)
    target: XY | None = None
    """The frontier goal being walked to."""
    goals: int = 0
    """Frontier goals set so far."""
    given_up: list[XY] = field(default_factory=list)
    known_free_m2: float = 0.0
    frontiers_left: int = 0
    finished: bool = False
    detail: str = "looking for the nearest frontier"

    def _near(self, a: XY, b: XY) -> bool:
        """Two frontier goals this near are the same frontier (``give_up_radius_m``)."""
        return math.dist(a, b) <= self.config.give_up_radius_m

    def _still_there(self, frontiers: Iterable[Frontier]) -> bool:
        """The target is still one of these frontiers."""
        target = self.target
        return target is not None and any(self._near(f.goal_xy_m, target) for f in frontiers)

    def _wanted(self, scan: FrontierScan) -> list[Frontier]:
        return [
            f for f in scan.frontiers if not any(self._near(f.goal_xy_m, g) for g in self.given_up)
        ]

    def _finish(self, detail: str, note: str) -> ExploreStep:
        self.finished = True
        self.detail = detail
        return ExploreStep(finished=True, event="; ".join(e for e in (note, detail) if e))

    def give_up(self, why: str) -> str:
        """The current target cannot be seen from where the robot can get: never again."""
        if self.target is None:
            return ""
        self.given_up.append(self.target)
        x, y = self.target
        self.target = None
        return f"frontier at ({x:.2f}, {y:.2f}) m given up: {why}"

    def update(self, scan: FrontierScan, reached: bool, no_path: bool) -> ExploreStep:
        """The newest frontiers, and whether the navigator has reached the target or found no
        path to it: the next goal (when it changes), or the end."""
        if self.finished:
            return ExploreStep(finished=True)
        self.known_free_m2 = scan.known_free_m2
        note = ""
        if no_path:
            note = self.give_up("no path to it")
        elif reached:
            # Standing on it and it is still a frontier: the camera cannot see the unknown
            # next to it from here (its 0.8 m blind zone). Walking on is the way to look.
            if self._still_there(scan.frontiers):
                note = self.give_up("reached, and still unseen from there")
            self.target = None
        wanted = self._wanted(scan)
        self.frontiers_left = len(wanted)
        if self.target is not None:
            if self._still_there(wanted):
                return ExploreStep(event=note)  # still there: keep walking to it
            self.target = None  # seen on the way: on to the next
        if not wanted:
            return self._finish(
                f"done: no reachable frontier left after {self.goals} frontier goals "
                f"({self.known_free_m2:.1f} m² of floor known)",
                note,
            )
        if self.goals >= self.config.max_goals:
            return self._finish(
                f"stopped after {self.goals} frontier goals (the bound), "
                f"{len(wanted)} frontiers left",
                note,
            )
        best = wanted[0]
        self.target = best.goal_xy_m
        self.goals += 1
        self.detail = (
            f"to frontier {self.goals} at ({best.goal_xy_m[0]:.2f}, {best.goal_xy_m[1]:.2f}) m, "
            f"{len(wanted)} left"
        )
        return ExploreStep(goal_xy_m=best.goal_xy_m, event=note)


__all__ = [
    "Exploration",
    "ExploreStep",
    "Frontier",
    "FrontierScan",
    "frontier_mask",
    "known_share",
    "next_frontier",
    "reachable_mask",
    "scan_frontiers",
]
