"""The true obstacle cells of a scene on a grid, and a planner's path through them.

``rasterise`` gives the mapping scenario its true footprints. ``shortest_length_m`` is the
path a planner with perfect knowledge of the world would walk: the boxes on the planning grid
(0.1 m), grown by the robot's lethal (inscribed) radius, A* and the any-angle pass. It is
*not* a lower bound on what the robot can walk (it keeps the planner's lethal radius); the
planning scenarios score against :mod:`scenarios.reference_path`, and the tests check that
bound never exceeds this.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from hexapod.sim.scenes import Box
from robot_core.mapping import PLANNING_GRID, GridSpec, PlanCell
from robot_core.mapping.costmap import inflation_costs
from robot_core.mapping.occupancy import MappingConfig
from robot_core.planning import AStarPlanner, PathFound, PlannerConfig, shorten_path

_MAPPING = MappingConfig()


def rasterise(
    boxes: Iterable[Box],
    grid: GridSpec = PLANNING_GRID,
    band_m: tuple[float, float] = (0.0, 2.0),
    grow_half_cell: bool = True,
) -> npt.NDArray[np.bool_]:
    """Cells of ``grid`` whose centre lies inside the footprint of a box that reaches into the
    height band ``band_m`` above the floor (``[ix, iy]`` indexing)."""
    n = grid.size_cells
    centres = grid.cell_to_world(np.indices((n, n)).reshape(2, -1).T)
    occupied = np.zeros(n * n, dtype=bool)
    for box in boxes:
        bottom = box.center_m[2] - box.size_m[2] / 2
        top = box.center_m[2] + box.size_m[2] / 2
        if top < band_m[0] or bottom > band_m[1]:
            continue
        c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
        dx = centres[:, 0] - box.center_m[0]
        dy = centres[:, 1] - box.center_m[1]
        u = c * dx + s * dy
        v = -s * dx + c * dy
        # Grow by half a cell so thin walls always cover the cells they cross.
        half = 0.5 * grid.resolution_m if grow_half_cell else 0.0
        occupied |= (np.abs(u) <= box.size_m[0] / 2 + half) & (
            np.abs(v) <= box.size_m[1] / 2 + half
        )
    return occupied.reshape(n, n)


def true_cost_map(boxes: Iterable[Box], mapping: MappingConfig = _MAPPING) -> npt.NDArray[np.uint8]:
    """The planning map of the true scene, inflation costs included (a map fully seen)."""
    occupied = rasterise(boxes)
    plan = inflation_costs(
        occupied,
        PLANNING_GRID.resolution_m,
        mapping.inscribed_radius_m,
        mapping.inflation_radius_m,
        mapping.cost_scaling_per_m,
    )
    plan[occupied] = PlanCell.OBSTACLE
    return plan


def true_planning_map(boxes: Iterable[Box]) -> npt.NDArray[np.uint8]:
    """The same, lethal or free only."""
    plan = true_cost_map(boxes)
    plan[plan < PlanCell.MARGIN] = PlanCell.FREE
    return plan


def shortest_length_m(
    boxes: Iterable[Box], start_xy: tuple[float, float], goal_xy: tuple[float, float]
) -> float:
    """Length (m) of the shortest collision-free any-angle path, or inf when there is none."""
    plan = true_planning_map(boxes)
    planner = AStarPlanner(PlannerConfig())
    planner.set_map(plan)
    cells, _ = PLANNING_GRID.world_to_cell([start_xy, goal_xy])
    result = planner.plan(
        (int(cells[0, 0]), int(cells[0, 1])), (int(cells[1, 0]), int(cells[1, 1]))
    )
    if not isinstance(result, PathFound):
        return math.inf
    assert planner.graph is not None
    short = shorten_path(list(result.cells), planner.graph.mask)
    points = PLANNING_GRID.cell_to_world(np.array(short))
    points[0], points[-1] = start_xy, goal_xy
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
