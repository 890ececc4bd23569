"""Share of the room scene's floor that is lethal, costly and free: the old margin rule beside
Nav2-style inflation (issue 13, item 2).

The camera is modelled as a 2-D ray caster on the true obstacle raster (0.05 m cells): the robot
stands at the start and turns a full circle; each ray (every 0.5°) returns the first obstacle
cell it meets within ``range_m`` (a hit) or floor returns beyond the 0.8 m blind zone. Both
rules then read the same :class:`OccupancyMap`. "Before" is the rule main had until this
change (a 9 × 9 square margin of 4 cells around every obstacle, and unknown cells within 5
cells of one taken as its hidden far side); "after" is :func:`planning_map`. Shares are over the
room's 4 m × 4 m interior (1600 planning cells).

Run: ``python -m hexapod.scenarios.costmap_report``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hexapod.scenarios.ground_truth_map import rasterise
from hexapod.sim.scenes import get_scene
from robot_core.mapping import OCCUPANCY_GRID, PLANNING_GRID, OccupancyMap, PlanCell, planning_map
from robot_core.mapping.costmap import cell_shares
from robot_core.mapping.planning_map import downsample, inflate


def legacy_planning_map(occ: OccupancyMap) -> npt.NDArray[np.uint8]:
    """The planning map before this change (margin 4 square, unseen disc 5), for comparison."""
    cfg = occ.cfg
    lo = occ.log_odds
    occupied, free = downsample(lo >= cfg.occupied_threshold, lo <= cfg.free_threshold, 2)
    plan = np.full(occupied.shape, PlanCell.UNKNOWN, dtype=np.uint8)
    plan[free] = PlanCell.FREE
    hidden = inflate(occupied, 5) & ~free & ~occupied
    plan[inflate(occupied | hidden, 4)] = PlanCell.MARGIN
    plan[occupied] = PlanCell.OBSTACLE
    return plan


def look_around(
    truth_fine: npt.NDArray[np.bool_], origin_xy: tuple[float, float], range_m: float = 3.0
) -> OccupancyMap:
    occ = OccupancyMap()
    res = OCCUPANCY_GRID.resolution_m
    steps = np.arange(0.8, range_m, res / 2)
    for _ in range(3):  # three sweeps, as the log-odds need repeated evidence
        for deg in np.arange(0.0, 360.0, 0.5):
            a = math.radians(float(deg))
            pts = np.stack(
                [origin_xy[0] + steps * math.cos(a), origin_xy[1] + steps * math.sin(a)], axis=1
            )
            cells, inside = OCCUPANCY_GRID.world_to_cell(pts)
            occ_along = np.zeros(len(steps), dtype=bool)
            occ_along[inside] = truth_fine[cells[inside, 0], cells[inside, 1]]
            first = int(np.argmax(occ_along)) if occ_along.any() else len(steps)
            hits = pts[first : first + 1] if first < len(steps) else np.zeros((0, 2))
            occ.integrate_xy(hits, pts[:first], np.array(origin_xy))
    return occ


def shares_before_after() -> dict[str, dict[str, float]]:
    boxes = get_scene("room").boxes
    truth_fine = rasterise(boxes, OCCUPANCY_GRID)
    occ = look_around(truth_fine, (0.0, 0.0))
    cells, _ = PLANNING_GRID.world_to_cell([[-1.95, -1.95], [1.95, 1.95]])
    (x0, y0), (x1, y1) = cells[0], cells[1]
    window = (slice(int(x0), int(x1) + 1), slice(int(y0), int(y1) + 1))
    return {
        "before": cell_shares(legacy_planning_map(occ)[window]),
        "after": cell_shares(planning_map(occ)[window]),
    }


def main() -> None:
    for name, shares in shares_before_after().items():
        text = ", ".join(f"{k} {100 * v:.1f} %" for k, v in shares.items())
        print(f"room scene, {name:6s}: {text}")  # CLI output


if __name__ == "__main__":
    main()
