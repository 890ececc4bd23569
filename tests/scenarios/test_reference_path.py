"""The planning yardstick is a lower bound: never longer than a collision-free path."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from hexapod.scenarios.ground_truth_map import shortest_length_m
from hexapod.scenarios.reference_path import (
    grown_box_polygon,
    lower_bound_length_m,
    segment_enters,
    shortest_path,
)
from hexapod.sim.scenes import Box, get_scene
from hexapod.sim.terrain import planning_box

R = 0.0625


def test_open_floor_is_the_straight_line() -> None:
    got = lower_bound_length_m((), R, (0.0, 0.0), (2.5, 0.8))
    assert got == pytest.approx(math.hypot(2.5, 0.8))


def test_around_one_box_by_hand() -> None:
    box = planning_box("b", 1.4, 0.0, 0.4, 0.8)
    # Tangent to the grown box's top edge: (0,0) → (1.2, 0.4+R) → (1.6, 0.4+R) → (2.8, 0).
    by_hand = 2 * math.hypot(1.2, 0.4 + R) + 0.4
    got = lower_bound_length_m((box,), R, (0.0, 0.0), (2.8, 0.0))
    assert got == pytest.approx(by_hand, abs=1e-9)
    assert got > 2.8  # the box is in the way


def test_grown_polygon_lies_inside_the_exact_grown_box_and_covers_the_box() -> None:
    box = Box("b", (0.3, -0.2, 0.1), (0.4, 0.2, 0.2), yaw_rad=0.7)
    poly = grown_box_polygon(box, R)
    c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
    d = poly - np.array(box.center_m[:2])
    u, v = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
    # Distance of every vertex from the box's rectangle: at most the clearance (inscribed).
    du = np.maximum(np.abs(u) - box.size_m[0] / 2, 0.0)
    dv = np.maximum(np.abs(v) - box.size_m[1] / 2, 0.0)
    assert np.all(np.hypot(du, dv) <= R + 1e-12)
    # The box itself is covered: its diagonal runs through the polygon's interior.
    corners = np.array(
        [[box.size_m[0] / 2, box.size_m[1] / 2], [-box.size_m[0] / 2, -box.size_m[1] / 2]]
    )
    world = np.array(box.center_m[:2]) + corners @ np.array([[c, s], [-s, c]])
    assert segment_enters(world[0], world[1], poly)


def test_touching_an_edge_is_not_entering() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert not segment_enters(np.array([-1.0, 0.0]), np.array([2.0, 0.0]), square)  # along it
    assert not segment_enters(np.array([-1.0, 1.0]), np.array([1.0, 3.0]), square)  # corner
    assert segment_enters(np.array([-1.0, 0.5]), np.array([2.0, 0.5]), square)  # through it
    assert not segment_enters(np.array([-1.0, 0.5]), np.array([-0.1, 0.5]), square)  # short


def test_walled_off_goal_has_no_path() -> None:
    pen = get_scene("planning-pen").boxes
    assert lower_bound_length_m(pen, R, (0.0, 0.0), (2.2, 0.0)) == math.inf
    open_pen = [b for b in pen if b.name != "gate"]
    assert lower_bound_length_m(open_pen, R, (0.0, 0.0), (2.2, 0.0)) == pytest.approx(2.2)


TWO_BOXES = (planning_box("a", 1.0, 0.3, 0.4, 0.6), planning_box("b", 2.0, -0.4, 0.5, 0.5))
PEN_OPEN = tuple(b for b in get_scene("planning-pen").boxes if b.name != "gate")


@pytest.mark.parametrize(
    ("boxes", "goal"),
    [
        (get_scene("planning-static").boxes, (2.8, 0.0)),
        (TWO_BOXES, (3.0, 0.0)),
        (PEN_OPEN, (2.2, 0.0)),
    ],
)
def test_never_longer_than_a_grid_path_that_keeps_a_larger_margin(
    boxes: tuple[Box, ...], goal: tuple[float, float]
) -> None:
    """The old reference (A* at the planner's 0.4 m margin) is a collision-free path for the
    body, so the lower bound must not exceed it; it may be shorter (it is what the old
    reference was not: a bound below everything the robot could walk)."""
    start = (0.0, 0.0)
    grid = shortest_length_m(boxes, start, goal)
    bound = lower_bound_length_m(boxes, R, start, goal)
    assert math.isfinite(grid)
    assert math.dist(start, goal) <= bound <= grid


def test_path_vertices_avoid_every_interior() -> None:
    boxes = get_scene("planning-static").boxes
    polys = [grown_box_polygon(b, R) for b in boxes]
    length, pts = shortest_path(polys, (0.0, 0.0), (2.8, 0.0))
    assert math.isfinite(length) and len(pts) >= 3
    for a, b in itertools.pairwise(pts):
        assert not any(segment_enters(a, b, p) for p in polys)
