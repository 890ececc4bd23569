"""The coarse planning map of thesis 3.10 / Fig. 3.9: 0.1 m cells, inflated as Nav2 does.

Each planning cell takes the worst of the occupancy cells it covers (occupied, else free if any
is free, else unknown). Unknown cells in an obstacle's *shadow* (behind it along the camera's
rays, :attr:`OccupancyMap.shadow`) are taken as its unseen far side. Seen and assumed obstacles
are then inflated (:mod:`robot_core.mapping.costmap`): lethal within the inscribed radius, a
decaying cost out to the inflation radius, so the robot can be planned as a point. Codes:
:class:`PlanCell` (``OBSTACLE`` = seen occupied, ``MARGIN`` = lethal, 1…252 = costly).
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

from robot_core.mapping.costmap import inflation_costs
from robot_core.mapping.occupancy import MappingConfig, OccupancyMap
from robot_core.planning.cells import PlanCell


def downsample(
    occupied: npt.NDArray[np.bool_], free: npt.NDArray[np.bool_], factor: int
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """Blocks of ``factor`` × ``factor`` fine cells: (any occupied, any free)."""
    n = occupied.shape[0] // factor
    occ = np.zeros((n, n), dtype=bool)
    fre = np.zeros((n, n), dtype=bool)
    for a in range(factor):
        for b in range(factor):
            occ |= occupied[a : n * factor : factor, b : n * factor : factor]
            fre |= free[a : n * factor : factor, b : n * factor : factor]
    return occ, fre


def inflate(obstacles: npt.NDArray[np.bool_], margin_cells: int) -> npt.NDArray[np.bool_]:
    """Obstacles grown by ``margin_cells`` in every direction (square structuring element)."""
    if margin_cells == 0:
        return obstacles.copy()
    kernel = np.ones((2 * margin_cells + 1, 2 * margin_cells + 1), dtype=np.uint8)
    grown = cv2.dilate(
        obstacles.astype(np.uint8), kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0
    )
    return np.asarray(grown.astype(bool))


def costmap_from_cells(
    occupied: npt.NDArray[np.bool_],
    free: npt.NDArray[np.bool_],
    hidden: npt.NDArray[np.bool_],
    cfg: MappingConfig,
) -> npt.NDArray[np.uint8]:
    """Planning map from planning-resolution masks: seen occupied, seen free, and assumed
    obstacle (an unseen far side; only where neither seen occupied nor seen free)."""
    plan = np.full(occupied.shape, PlanCell.UNKNOWN, dtype=np.uint8)
    plan[free] = PlanCell.FREE
    assumed = hidden & ~free & ~occupied
    costs = inflation_costs(
        occupied | assumed,
        cfg.planning.resolution_m,
        cfg.inscribed_radius_m,
        cfg.inflation_radius_m,
        cfg.cost_scaling_per_m,
    )
    touched = costs > 0
    plan[touched] = costs[touched]
    plan[occupied] = PlanCell.OBSTACLE
    return plan


def planning_map(occ: OccupancyMap, cfg: MappingConfig | None = None) -> npt.NDArray[np.uint8]:
    """The 200 × 200 uint8 planning map (``plan[ix, iy]``) in :class:`PlanCell` codes."""
    cfg = cfg if cfg is not None else occ.cfg
    lo = occ.log_odds
    factor = cfg.downsample_factor
    occ_fine, free_fine = lo >= cfg.occupied_threshold, lo <= cfg.free_threshold
    occupied, free = downsample(occ_fine, free_fine, factor)
    hidden, _ = downsample(occ.shadow & ~occ_fine & ~free_fine, np.zeros_like(free_fine), factor)
    return costmap_from_cells(occupied, free, hidden, cfg)
