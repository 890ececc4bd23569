"""Frontiers: known free next to unknown, reachable, nearest first; none once all is known."""

from __future__ import annotations

import numpy as np

from robot_core.mapping import OCCUPANCY_GRID as OCC
from robot_core.mapping import MappingConfig, OccupancyMap, planning_map
from robot_core.mapping.grid import CellState
from robot_core.navigation.explore import frontier_mask, known_share, next_frontier


def _map(
    free_box_m: tuple[float, float, float, float], walls_x_m: tuple[float, ...] = ()
) -> OccupancyMap:
    """An occupancy map: a known free rectangle (x0, x1, y0, y1), walls across it at x."""
    om = OccupancyMap(MappingConfig())
    x0, x1, y0, y1 = free_box_m
    xs = np.arange(x0, x1, 0.05) + 0.025
    ys = np.arange(y0, y1, 0.05) + 0.025
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    cells, _ = OCC.world_to_cell(np.stack([gx.ravel(), gy.ravel()], axis=1))
    om.log_odds[cells[:, 0], cells[:, 1]] = om.cfg.log_odds_min
    for wx in walls_x_m:
        wcells, _ = OCC.world_to_cell(np.stack([np.full_like(ys, wx), ys], axis=1))
        om.log_odds[wcells[:, 0], wcells[:, 1]] = om.cfg.log_odds_max
    return om


def test_frontier_is_free_next_to_unknown() -> None:
    om = _map((-1.0, 1.0, -1.0, 1.0))
    mask = frontier_mask(om.states())
    assert mask.any()
    assert not (mask & (om.states() != CellState.FREE)).any()


def test_nearest_reachable_frontier_first() -> None:
    om = _map((-0.5, 2.0, -1.0, 1.0))  # the free floor reaches further towards +x
    f = next_frontier(om.states(), planning_map(om), (0.0, 0.0))
    assert f is not None
    assert f.goal_xy_m[0] < 0  # the -x edge (0.5 m away) before the +x edge (2 m)


def test_a_frontier_behind_a_wall_is_not_reachable() -> None:
    om = _map((-0.5, 2.0, -2.5, 2.5), walls_x_m=(-0.45,))  # wall right at the -x edge
    f = next_frontier(om.states(), planning_map(om), (0.5, 0.0))
    assert f is not None
    assert f.goal_xy_m[0] > -0.45  # not behind the wall


def test_all_known_means_no_frontier() -> None:
    om = OccupancyMap(MappingConfig())
    om.log_odds[:] = om.cfg.log_odds_min  # the whole grid known free
    assert next_frontier(om.states(), planning_map(om), (0.0, 0.0)) is None
    truth = np.zeros(OCC.shape, dtype=bool)
    truth[190:210, 190:210] = True
    assert known_share(om.states(), truth) == 1.0
    assert known_share(_map((0.0, 0.2, 0.0, 0.2)).states(), truth) < 0.1
