"""planning-random's pieces: the scoring (with a control run that must fail) and the goals."""

from __future__ import annotations

import math

import numpy as np

from hexapod.scenarios.planning_random import (
    GOAL_CLEARANCE_M,
    GOAL_RANGE_M,
    GoalRun,
    box_distance_m,
    draw_goal,
    random_field,
    scene_for_seed,
    score_goals,
)


def _run(goal, end, walked=2.0, shortest=1.9) -> GoalRun:
    return GoalRun(goal, (0.0, 0.0), end, walked, shortest, "goal reached")


def test_a_good_row_of_goals_passes() -> None:
    runs = [_run((1.0 + i, 0.0), (1.0 + i + 0.05, 0.0)) for i in range(10)]
    result = score_goals("x", runs, set())
    assert result.passed, result.criteria
    assert result.metrics["truth_error_worst_m"] == 0.05


def test_control_runs_fail_each_criterion() -> None:
    good = [_run((1.0, 0.0), (1.05, 0.0)) for _ in range(49)]
    # One miss in 50 is 98 %: passes; two misses fail the reach rate.
    one_miss = score_goals("x", [*good, _run((1.0, 0.0), (1.3, 0.0))], set())
    assert one_miss.criteria[0].passed
    two = score_goals("x", [*good[:48], *[_run((1.0, 0.0), (1.3, 0.0))] * 2], set())
    assert not two.criteria[0].passed and not two.passed
    touched = score_goals("x", good, {"rand_3"})
    assert not touched.criteria[1].passed
    detour = score_goals("x", [_run((1.0, 0.0), (1.0, 0.0), walked=3.0, shortest=2.0)], set())
    assert not detour.criteria[2].passed


def test_each_goal_reports_the_robots_own_pose_and_heading_error() -> None:
    runs = [
        GoalRun((1.0, 0.0), (0.0, 0.0), (1.0, 0.0), 1.0, 1.0, "goal reached", 0.0123, -2.3456),
        _run((2.0, 0.0), (2.0, 0.0)),
    ]
    per_goal = score_goals("x", runs, set()).metrics["per_goal"]
    assert (per_goal[0]["pose_error_m"], per_goal[0]["heading_error_deg"]) == (0.012, -2.35)
    assert (per_goal[1]["pose_error_m"], per_goal[1]["heading_error_deg"]) == (None, None)


def test_goals_lie_on_free_reachable_floor_in_range() -> None:
    rng = np.random.default_rng(3)
    boxes = random_field(rng)
    assert 6 <= len(boxes) <= 9
    assert all(0.15 <= s <= 0.5 for b in boxes for s in b.size_m[:2])
    assert any(b.yaw_rad != 0.0 for b in boxes)
    here = (0.0, 0.0)
    for _ in range(5):
        goal = draw_goal(rng, boxes, here, 3.5)
        assert box_distance_m(boxes, *goal) >= GOAL_CLEARANCE_M
        assert GOAL_RANGE_M[0] - 1e-3 <= math.dist(goal, here) <= GOAL_RANGE_M[1] + 1e-3
        here = goal


def test_seeds_alternate_random_fields_and_the_room() -> None:
    assert scene_for_seed(1).name == "room"
    a, b = scene_for_seed(0), scene_for_seed(2)
    assert a.boxes != b.boxes and scene_for_seed(0).boxes == a.boxes
