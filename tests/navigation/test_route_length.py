"""The route the navigator's planner takes around planning-static's box on the scene's true
map: the inflation costs keep it clear of the box without a long detour (issue 13's walked
length ≤ 1.25 × the true shortest path leaves the follower and the gait little room)."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from robot_core.mapping import PLANNING_GRID, PlanCell
from robot_core.mapping.costmap import inflation_costs
from robot_core.mapping.occupancy import MappingConfig
from robot_core.navigation.path_planner import PathPlannerCore, PlanJob
from scenarios.ground_truth_map import rasterise
from scenarios.reference_path import lower_bound_length_m
from sim.scenes import get_scene

START, GOAL = (0.0, 0.0), (2.8, 0.0)  # planning-static's


def _route(cfg: MappingConfig) -> tuple[tuple[float, float], ...]:
    occupied = rasterise(get_scene("planning-static").boxes)
    costs = inflation_costs(
        occupied,
        PLANNING_GRID.resolution_m,
        cfg.inscribed_radius_m,
        cfg.inflation_radius_m,
        cfg.cost_scaling_per_m,
    )
    plan = np.where(costs > 0, costs, PlanCell.FREE).astype(np.uint8)
    plan[occupied] = PlanCell.OBSTACLE
    cells, _ = PLANNING_GRID.world_to_cell([START, GOAL])
    job = PlanJob(
        goal_epoch=0,
        start=(int(cells[0, 0]), int(cells[0, 1])),
        goal=(int(cells[1, 0]), int(cells[1, 1])),
        start_xy_m=START,
        goal_xy_m=GOAL,
        plan=plan,
        map_version=1,
    )
    result = PathPlannerCore().handle(job).result
    assert isinstance(result, tuple)
    return result


def _ratio(route: tuple[tuple[float, float], ...]) -> float:
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(route))
    bound = lower_bound_length_m(get_scene("planning-static").boxes, 0.0625, START, GOAL)
    return length / bound


@pytest.mark.parametrize(
    ("cost_scaling_per_m", "within"),
    [(MappingConfig().cost_scaling_per_m, True), (5.0, False)],  # 5 /m: the old default
)
def test_the_route_around_a_box_is_at_most_1_17_times_the_true_lower_bound(
    cost_scaling_per_m: float, within: bool
) -> None:
    route = _route(replace(MappingConfig(), cost_scaling_per_m=cost_scaling_per_m))
    ratio = _ratio(route)
    # measured: 1.15 × at 20 /m (|y| ≤ 0.85 m); 1.23 × at 5 /m (|y| up to 1.05 m)
    assert (ratio <= 1.17) is within, ratio
    # the route still keeps clear of the box (0.4 × 0.8 m at x = 1.4): sampled every 2 cm,
    # no point beside the box lies within the 0.28 m inscribed radius of its long side
    points = [
        (a[0] + (b[0] - a[0]) * k / 50, a[1] + (b[1] - a[1]) * k / 50)
        for a, b in itertools.pairwise(route)
        for k in range(51)
    ]
    beside = [abs(y) for x, y in points if abs(x - 1.4) <= 0.2]
    assert beside and min(beside) >= 0.4 + 0.28, min(beside, default=None)
