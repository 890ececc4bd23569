"""Nav2-style inflation of the planning map (``nav2_costmap_2d``'s inflation layer).

Every planning cell gets a cost from its Euclidean distance ``d`` (cell centre to the nearest
obstacle cell's centre, metres):

* ``d`` within the robot's inscribed radius plus half a cell (the obstacle cell's own half
  width): lethal (:data:`PlanCell.MARGIN`) — the feet would touch it;
* up to ``inflation_radius_m``: ``round(252 · exp(-cost_scaling_per_m · (d - lethal_m)))``,
  clipped to 1…252 (traversable, but the planner pays for it);
* beyond: no cost.

So the planner keeps clear of obstacles where there is room and still takes a passage the
body fits through. Pure numpy/OpenCV on boolean grids; no I/O.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

from robot_core.planning.cells import PlanCell

MAX_COST = int(PlanCell.MARGIN) - 1
"""The highest traversable cost (252, Nav2's ``INSCRIBED_INFLATED_OBSTACLE`` − 1)."""


def distance_to_obstacle_m(
    obstacles: npt.NDArray[np.bool_], resolution_m: float
) -> npt.NDArray[np.float32]:
    """Per cell, the Euclidean distance (m) between its centre and the nearest obstacle
    cell's centre (0 on an obstacle, +inf on a map without obstacles)."""
    if not obstacles.any():
        return np.full(obstacles.shape, np.inf, dtype=np.float32)
    src = np.where(obstacles, 0, 1).astype(np.uint8)
    dist = cv2.distanceTransform(src, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return np.asarray(dist * np.float32(resolution_m), dtype=np.float32)


def lethal_distance_m(inscribed_radius_m: float, resolution_m: float) -> float:
    """Centre-to-centre distance below which a cell is lethal: the inscribed radius plus the
    obstacle cell's half width (a robot centred there would reach into the obstacle cell)."""
    return inscribed_radius_m + 0.5 * resolution_m


def inflation_costs(
    obstacles: npt.NDArray[np.bool_],
    resolution_m: float,
    inscribed_radius_m: float,
    inflation_radius_m: float,
    cost_scaling_per_m: float,
) -> npt.NDArray[np.uint8]:
    """uint8 costs: 0 free, 1…252 costly, :data:`PlanCell.MARGIN` lethal (obstacles included)."""
    dist = distance_to_obstacle_m(obstacles, resolution_m)
    lethal_m = lethal_distance_m(inscribed_radius_m, resolution_m)
    out = np.zeros(obstacles.shape, dtype=np.uint8)
    with np.errstate(over="ignore", invalid="ignore"):
        decay = MAX_COST * np.exp(-cost_scaling_per_m * (dist - lethal_m))
    costly = (dist >= lethal_m) & (dist <= inflation_radius_m)
    out[costly] = np.clip(np.rint(decay[costly]), 1, MAX_COST).astype(np.uint8)
    out[dist < lethal_m] = PlanCell.MARGIN
    return out


def cell_shares(plan: npt.NDArray[np.uint8]) -> dict[str, float]:
    """Shares of a planning map's cells that are lethal, costly, free and unknown (sum 1)."""
    n = float(plan.size)
    lethal = int(np.count_nonzero((plan >= PlanCell.MARGIN) & (plan != PlanCell.UNKNOWN)))
    costly = int(np.count_nonzero((plan > PlanCell.FREE) & (plan < PlanCell.MARGIN)))
    free = int(np.count_nonzero(plan == PlanCell.FREE))
    unknown = int(np.count_nonzero(plan == PlanCell.UNKNOWN))
    return {"lethal": lethal / n, "costly": costly / n, "free": free / n, "unknown": unknown / n}


__all__ = [
    "MAX_COST",
    "cell_shares",
    "distance_to_obstacle_m",
    "inflation_costs",
    "lethal_distance_m",
]
