"""How short can mode 5's planner make a walk at all? Its path on the *true* map (perfect
knowledge, no following error) against the planning scenarios' length yardstick (issue 9).

For ``planning-static`` (the scene's box, start (0, 0), goal (2.8, 0)) and ``planning-dynamic``
(its 0.4 × 0.6 m box where it drops in seed 0, about (1.8, 0), from (0.5, 0) to (3, 0)): the
true lower bound (boxes grown by the body's clearance), the ideal walk at the planner's
margin and the scenario's limit (1.05 × ideal / bound), beside the planner's own path — D* Lite
on the true obstacle raster with the configured inflation, then the same any-angle shortening
as robot-core — for the configured costs and for costs switched off (lethal cells only). Each
row gives its length ÷ the lower bound and its least true clearance to a box edge.

Run: ``python -m hexapod.scenarios.planner_floor``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

import numpy as np

from hexapod.scenarios.ground_truth_map import true_cost_map
from hexapod.scenarios.planning import FOLLOW_ALLOWANCE, body_clearance_m, planner_margin_m
from hexapod.scenarios.reference_path import lower_bound_length_m
from hexapod.sim.scenes import Box, get_scene
from hexapod.sim.terrain import planning_box
from robot_core.mapping import PLANNING_GRID
from robot_core.mapping.occupancy import MappingConfig
from robot_core.navigation.path_planner import PathPlannerCore, PlanJob
from robot_core.planning import PlannerConfig

XY = tuple[float, float]


@dataclass(frozen=True)
class Case:
    name: str
    boxes: tuple[Box, ...]
    start: XY
    goal: XY


CASES = (
    Case("planning-static", get_scene("planning-static").boxes, (0.0, 0.0), (2.8, 0.0)),
    Case(
        "planning-dynamic", (planning_box("dropped", 1.8, 0.0, 0.4, 0.6),), (0.5, 0.0), (3.0, 0.0)
    ),
)


def clearance_to_boxes_m(p: XY, boxes: tuple[Box, ...]) -> float:
    """Distance from ``p`` to the nearest box footprint (axis-aligned boxes)."""
    best = math.inf
    for b in boxes:
        dx = max(abs(p[0] - b.center_m[0]) - b.size_m[0] / 2, 0.0)
        dy = max(abs(p[1] - b.center_m[1]) - b.size_m[1] / 2, 0.0)
        best = min(best, math.hypot(dx, dy))
    return best


def planned_path(case: Case, mapping: MappingConfig, planner: PlannerConfig) -> tuple[XY, ...]:
    """The path robot-core's planning core gives on the true map of ``case``."""
    plan = true_cost_map(case.boxes, mapping)
    cells, _ = PLANNING_GRID.world_to_cell([case.start, case.goal])
    job = PlanJob(
        goal_epoch=0,
        start=(int(cells[0, 0]), int(cells[0, 1])),
        goal=(int(cells[1, 0]), int(cells[1, 1])),
        start_xy_m=case.start,
        goal_xy_m=case.goal,
        plan=plan,
        map_version=0,
    )
    result = PathPlannerCore(planner).handle(job).result
    assert isinstance(result, tuple), result
    return result


def path_figures(path: tuple[XY, ...], boxes: tuple[Box, ...]) -> tuple[float, float]:
    """Length (m) and least true clearance (m) of a polyline."""
    pts = np.asarray(path)
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    dense = np.concatenate([np.linspace(a, b, 40) for a, b in itertools.pairwise(pts)])
    return length, min(clearance_to_boxes_m((float(x), float(y)), boxes) for x, y in dense)


def report() -> str:
    mapping, planner = MappingConfig(), PlannerConfig()
    variants = (
        ("configured costs", planner),
        ("lethal cells only (cost_weight 0)", replace(planner, cost_weight=0)),
    )
    lines = [
        "| scenario | lower bound m | ideal at the margin ÷ bound | limit | planner | "
        "planned ÷ bound | least clearance m |",
        "|---|---|---|---|---|---|---|",
    ]
    for case in CASES:
        bound = lower_bound_length_m(case.boxes, body_clearance_m(), case.start, case.goal)
        ideal = lower_bound_length_m(case.boxes, planner_margin_m(), case.start, case.goal)
        for label, config in variants:
            length, clearance = path_figures(planned_path(case, mapping, config), case.boxes)
            lines.append(
                f"| {case.name} | {bound:.3f} | {ideal / bound:.3f} | "
                f"{FOLLOW_ALLOWANCE * ideal / bound:.3f} | {label} | {length / bound:.3f} | "
                f"{clearance:.3f} |"
            )
    return "\n".join(lines)


if __name__ == "__main__":
    print(report())
