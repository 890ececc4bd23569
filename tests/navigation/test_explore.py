"""Frontiers: known free next to unknown, reachable, nearest first; none once all is known."""

from __future__ import annotations

import math

import numpy as np

from robot_core.config import ExploreConfig
from robot_core.mapping import OCCUPANCY_GRID as OCC
from robot_core.mapping import MappingConfig, OccupancyMap, planning_map
from robot_core.mapping.grid import CellState
from robot_core.navigation.explore import (
    Exploration,
    Frontier,
    FrontierScan,
    frontier_mask,
    known_share,
    next_frontier,
    scan_frontiers,
)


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


# --- the behaviour's bookkeeping -------------------------------------------------------------


def _scan(*goals: tuple[float, float], known_m2: float = 4.0) -> FrontierScan:
    robot = (0.0, 0.0)
    found = [Frontier(10, g, math.dist(g, robot)) for g in goals]
    return FrontierScan(tuple(sorted(found, key=lambda f: f.distance_m)), known_m2)


def test_exploration_walks_to_the_nearest_and_keeps_it_while_it_is_unseen() -> None:
    ex = Exploration(ExploreConfig())
    step = ex.update(_scan((2.0, 0.0), (1.0, 0.0)), reached=False, no_path=False)
    assert step.goal_xy_m == (1.0, 0.0) and ex.goals == 1
    # The frontier shrank a little (its nearest cell moved 0.2 m): still the same target.
    step = ex.update(_scan((2.0, 0.0), (1.2, 0.0)), reached=False, no_path=False)
    assert step.goal_xy_m is None and not step.finished and ex.target == (1.0, 0.0)
    # Seen on the way (gone from the scan): on to the next.
    step = ex.update(_scan((2.0, 0.0)), reached=False, no_path=False)
    assert step.goal_xy_m == (2.0, 0.0) and ex.goals == 2


def test_no_path_or_reached_and_still_unseen_gives_a_frontier_up_for_good() -> None:
    ex = Exploration(ExploreConfig(give_up_radius_m=0.4))
    ex.update(_scan((1.0, 0.0), (3.0, 0.0)), reached=False, no_path=False)
    step = ex.update(_scan((1.0, 0.0), (3.0, 0.0)), reached=False, no_path=True)
    assert step.goal_xy_m == (3.0, 0.0) and "no path" in step.event
    step = ex.update(_scan((1.1, 0.0), (3.0, 0.0)), reached=True, no_path=False)
    assert "still unseen" in step.event
    # Both given up (1.1 is within the radius of 1.0): nothing left, the exploration ends.
    assert step.finished and ex.finished and "no reachable frontier left" in ex.detail
    assert ex.update(_scan((5.0, 0.0)), reached=False, no_path=False).finished  # stays ended


def test_reached_and_seen_moves_on_without_giving_up() -> None:
    ex = Exploration(ExploreConfig())
    ex.update(_scan((1.0, 0.0)), reached=False, no_path=False)
    step = ex.update(_scan((0.5, 2.0)), reached=True, no_path=False)
    assert step.goal_xy_m == (0.5, 2.0) and ex.given_up == []


def test_the_goal_bound_ends_it_saying_so() -> None:
    ex = Exploration(ExploreConfig(max_goals=2))
    assert ex.update(_scan((1.0, 0.0)), reached=False, no_path=False).goal_xy_m is not None
    assert ex.update(_scan((2.0, 0.0)), reached=True, no_path=False).goal_xy_m is not None
    step = ex.update(_scan((3.0, 0.0)), reached=True, no_path=False)
    assert step.finished and "stopped after 2" in step.event


def test_scan_counts_the_known_floor_and_skips_frontiers_in_the_blind_zone() -> None:
    om = _map((-1.0, 1.0, -1.0, 1.0))  # 2 m x 2 m of known free floor
    scan = scan_frontiers(om.states(), planning_map(om), (0.0, 0.0))
    # Within a cell of 4 m² (the inflation of the unknown rim does not shrink it: unknown is
    # not an obstacle), and its edges a frontier, 1 m away.
    assert 3.0 <= scan.known_free_m2 <= 4.2, scan.known_free_m2
    assert scan.frontiers and all(0.9 <= f.distance_m <= 1.5 for f in scan.frontiers)
    # Frontier cells nearer than the camera sees (its blind zone) are no goals: with the
    # robot at a corner, its nearest frontier is farther than the minimum.
    corner = scan_frontiers(om.states(), planning_map(om), (0.8, 0.8), min_distance_m=0.9)
    assert corner.frontiers and min(f.distance_m for f in corner.frontiers) >= 0.9
    # Control: a minimum beyond every frontier leaves none.
    assert (
        scan_frontiers(om.states(), planning_map(om), (0.0, 0.0), min_distance_m=3.0).frontiers
        == ()
    )
