"""Frontiers for "map the room" (issue 14, item 4): where known free floor meets the unknown.

The pure core of exploration: from the occupancy states and the planning map, the frontier
cells (known free, next to unknown) that the robot can reach, grouped into connected
frontiers, and the nearest one's goal. A behaviour would walk to :func:`next_frontier` until
it returns None (nothing left to see) — **not wired yet**: no mode-5 sub-command, page
button or ``explore`` scenario uses it (docs/localisation.md says so).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from robot_core.mapping.grid import OCCUPANCY_GRID, PLANNING_GRID, CellState, GridSpec
from robot_core.planning.cells import is_blocked


@dataclass(frozen=True)
class Frontier:
    """One connected frontier: its size and the reachable planning cell to walk to."""

    cells: int
    goal_xy_m: tuple[float, float]
    path_cells: int
    """Planning cells from the robot to the goal (4-connected, on unblocked cells)."""


def frontier_mask(states: npt.NDArray[np.uint8]) -> npt.NDArray[np.bool_]:
    """Occupancy cells that are FREE with an UNKNOWN 4-neighbour."""
    free = states == CellState.FREE
    unknown = (states == CellState.UNKNOWN).astype(np.uint8)
    kernel = np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], dtype=np.uint8)
    near_unknown = cv2.dilate(unknown, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0) > 0
    return np.asarray(free & near_unknown)


def reachable_steps(
    plan: npt.NDArray[np.uint8], start_xy_m: tuple[float, float], grid: GridSpec = PLANNING_GRID
) -> npt.NDArray[np.int32]:
    """4-connected steps from the robot's planning cell to every unblocked cell (−1: none)."""
    blocked = is_blocked(plan)
    (c,), _ = grid.world_to_cell([start_xy_m])
    n = grid.size_cells
    steps = np.full((n, n), -1, dtype=np.int32)
    start = (int(c[0]), int(c[1]))
    steps[start] = 0
    queue = deque([start])
    while queue:
        i, j = queue.popleft()
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < n and 0 <= b < n and steps[a, b] < 0 and not blocked[a, b]:
                steps[a, b] = steps[i, j] + 1
                queue.append((a, b))
    return steps


def frontiers(
    states: npt.NDArray[np.uint8],
    plan: npt.NDArray[np.uint8],
    start_xy_m: tuple[float, float],
    min_cells: int = 4,
) -> list[Frontier]:
    """Reachable frontiers of at least ``min_cells`` occupancy cells, nearest (by path) first."""
    mask = frontier_mask(states).astype(np.uint8)
    count, labels = cv2.connectedComponents(mask, connectivity=8)
    steps = reachable_steps(plan, start_xy_m)
    factor = round(PLANNING_GRID.resolution_m / OCCUPANCY_GRID.resolution_m)
    found: list[Frontier] = []
    for label in range(1, count):
        cells = np.argwhere(labels == label)
        if cells.shape[0] < min_cells:
            continue
        plan_cells = np.unique(cells // factor, axis=0)
        d = steps[plan_cells[:, 0], plan_cells[:, 1]]
        ok = d >= 0
        if not ok.any():
            continue  # seen only across a blocked margin: not reachable
        k = int(np.argmin(np.where(ok, d, np.iinfo(np.int32).max)))
        ((x, y),) = PLANNING_GRID.cell_to_world(plan_cells[k][None, :])
        found.append(Frontier(int(cells.shape[0]), (float(x), float(y)), int(d[k])))
    return sorted(found, key=lambda f: f.path_cells)


def next_frontier(
    states: npt.NDArray[np.uint8],
    plan: npt.NDArray[np.uint8],
    start_xy_m: tuple[float, float],
    min_cells: int = 4,
) -> Frontier | None:
    """The nearest reachable frontier, or None when the reachable floor is all known."""
    found = frontiers(states, plan, start_xy_m, min_cells)
    return found[0] if found else None


def known_share(states: npt.NDArray[np.uint8], reachable_truth: npt.NDArray[np.bool_]) -> float:
    """Share of the truly reachable floor (occupancy cells, a scenario's truth) now known."""
    total = int(reachable_truth.sum())
    if total == 0:
        return 1.0
    return float((reachable_truth & (states != CellState.UNKNOWN)).sum() / total)


__all__ = ["Frontier", "frontier_mask", "frontiers", "known_share", "next_frontier"]
