"""The coarse planning map of thesis 3.10 / Fig. 3.9: 0.1 m cells, a margin around obstacles.

Each planning cell takes the worst of the occupancy cells it covers (occupied, else free if any
is free, else unknown). Unknown cells within ``unseen_depth_cells`` of an obstacle are taken as
its unseen far side; every obstacle (seen or assumed) then grows ``margin_cells`` cells in all
directions (a (2m+1)² square, as Fig. 3.9 draws it) so the robot can be planned as a point.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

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


def planning_map(occ: OccupancyMap, cfg: MappingConfig | None = None) -> npt.NDArray[np.uint8]:
    """The 200 × 200 uint8 planning map (``plan[ix, iy]``) in :class:`PlanCell` codes."""
    cfg = cfg if cfg is not None else occ.cfg
    lo = occ.log_odds
    occupied, free = downsample(
        lo >= cfg.occupied_threshold, lo <= cfg.free_threshold, cfg.downsample_factor
    )
    plan = np.full(occupied.shape, PlanCell.UNKNOWN, dtype=np.uint8)
    plan[free] = PlanCell.FREE
    # The unseen far side of an obstacle: unknown cells next to it are assumed to be obstacle.
    hidden = inflate(occupied, cfg.unseen_depth_cells) & ~free & ~occupied
    blocked = occupied | hidden
    plan[inflate(blocked, cfg.margin_cells)] = PlanCell.MARGIN
    plan[occupied] = PlanCell.OBSTACLE
    return plan
