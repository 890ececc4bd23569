"""The planner's path on the true map (perfect knowledge) against the length yardstick: never
shorter than the true lower bound, never nearer a box than the planner's margin."""

from __future__ import annotations

from dataclasses import replace

import pytest

from hexapod.scenarios.planner_floor import CASES, Case, path_figures, planned_path
from hexapod.scenarios.planning import body_clearance_m, planner_margin_m
from hexapod.scenarios.reference_path import lower_bound_length_m
from robot_core.mapping.occupancy import MappingConfig
from robot_core.planning import PlannerConfig


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
@pytest.mark.parametrize("cost_weight", [PlannerConfig().cost_weight, 0])
def test_the_planned_path_respects_the_lower_bound_and_the_margin(
    case: Case, cost_weight: int
) -> None:
    path = planned_path(case, MappingConfig(), replace(PlannerConfig(), cost_weight=cost_weight))
    length, clearance = path_figures(path, case.boxes)
    bound = lower_bound_length_m(case.boxes, body_clearance_m(), case.start, case.goal)
    assert length >= bound
    assert clearance >= planner_margin_m() - 1e-6
