"""Line of sight and any-angle shortening against exact geometry."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.planning import LETHAL, AStarPlanner, PathFound, line_of_sight, shorten_path
from robot_core.planning.any_angle import _shorten_scalar, polyline_length, touched_cells
from tests.planning.test_planners import grids

coords = st.tuples(st.integers(0, 9), st.integers(0, 9))


def _segment_meets_square(a, b, r: int, c: int) -> bool:
    """Exact Liang–Barsky test: does the centre segment a–b meet the closed square of (r, c)?"""
    p0 = (Fraction(2 * a[0] + 1, 2), Fraction(2 * a[1] + 1, 2))
    p1 = (Fraction(2 * b[0] + 1, 2), Fraction(2 * b[1] + 1, 2))
    t0, t1 = Fraction(0), Fraction(1)
    for axis, lo in ((0, r), (1, c)):
        d = p1[axis] - p0[axis]
        for p, q in ((-d, p0[axis] - lo), (d, lo + 1 - p0[axis])):
            if p == 0:
                if q < 0:
                    return False
                continue
            t = q / p
            if p < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    return t0 <= t1


@settings(max_examples=300, deadline=None)
@given(coords, coords)
def test_touched_cells_are_exactly_the_closed_squares_met(a, b) -> None:
    got = set(touched_cells(a, b))
    expected = {
        (r, c) for r in range(-1, 11) for c in range(-1, 11) if _segment_meets_square(a, b, r, c)
    }
    assert got == expected


def test_diagonal_touches_both_corner_cells() -> None:
    free = np.ones((2, 2), bool)
    free[0, 1] = False
    assert not line_of_sight(free, (0, 0), (1, 1))
    assert line_of_sight(np.ones((2, 2), bool), (0, 0), (1, 1))


def _segment_clear_by_sampling(free: np.ndarray, a, b, n: int = 400) -> bool:
    """Independent check: points along the segment, with a small margin, stay in free cells."""
    h, w = free.shape
    eps = 1e-6
    for t in np.linspace(0.0, 1.0, n):
        y = a[0] + 0.5 + t * (b[0] - a[0])
        x = a[1] + 0.5 + t * (b[1] - a[1])
        for dy in (-eps, eps):
            for dx in (-eps, eps):
                r, c = int(np.floor(y + dy)), int(np.floor(x + dx))
                if 0 <= r < h and 0 <= c < w and not free[r, c]:
                    return False
    return True


@settings(max_examples=120, deadline=None)
@given(grids(max_side=16), st.data())
def test_shortened_path_never_crosses_lethal_cells(grid, data) -> None:
    h, w = grid.shape
    start = (data.draw(st.integers(0, h - 1)), data.draw(st.integers(0, w - 1)))
    goal = (data.draw(st.integers(0, h - 1)), data.draw(st.integers(0, w - 1)))
    planner = AStarPlanner()
    planner.set_map(grid)
    result = planner.plan(start, goal)
    if not isinstance(result, PathFound):
        return
    free = grid < LETHAL
    short = shorten_path(result.cells, free)
    assert short[0] == start and short[-1] == goal
    indices = [result.cells.index(c) for c in short]
    assert indices == sorted(indices), "shortened path must be a subsequence"
    for a, b in itertools.pairwise(short):
        assert _segment_clear_by_sampling(free, a, b), (a, b)
    assert polyline_length(short) <= polyline_length(result.cells) + 1e-9


def test_staircase_becomes_one_segment() -> None:
    free = np.ones((40, 40), bool)
    planner = AStarPlanner()
    planner.set_map(~free)
    result = planner.plan((0, 0), (10, 30))
    assert isinstance(result, PathFound) and len(result.cells) == 31
    assert shorten_path(result.cells, free) == [(0, 0), (10, 30)]


def test_shortening_bends_at_an_obstacle_corner() -> None:
    grid = np.zeros((20, 20), np.uint8)
    grid[5:15, 10] = LETHAL
    planner = AStarPlanner()
    planner.set_map(grid)
    result = planner.plan((10, 2), (10, 18))
    assert isinstance(result, PathFound)
    short = shorten_path(result.cells, grid < LETHAL)
    assert 3 <= len(short) <= 4
    assert polyline_length(short) < result.cost / 1000


@settings(max_examples=200, deadline=None)
@given(grids(max_side=24), st.data())
def test_vectorised_shortening_equals_scalar_reference(grid, data) -> None:
    """Any cell sequence (not only planner paths, off-map cells too): same output as the
    one-test-per-candidate reference."""
    h, w = grid.shape
    n = data.draw(st.integers(0, 60))
    cell = st.tuples(st.integers(-1, h), st.integers(-1, w))
    cells = [data.draw(cell) for _ in range(n)]
    free = grid < LETHAL
    assert shorten_path(cells, free) == _shorten_scalar(cells, free)


def test_vectorised_shortening_equals_scalar_on_long_paths() -> None:
    """Full-size map, long planner paths (several batches per anchor)."""
    rng = np.random.default_rng(5)
    grid = np.where(rng.random((200, 200)) < 0.03, LETHAL, 0).astype(np.uint8)
    planner = AStarPlanner()
    planner.set_map(grid)
    free = grid < LETHAL
    checked = 0
    for _ in range(20):
        start = (int(rng.integers(200)), int(rng.integers(200)))
        goal = (int(rng.integers(200)), int(rng.integers(200)))
        result = planner.plan(start, goal)
        if isinstance(result, PathFound) and len(result.cells) > 60:
            assert shorten_path(result.cells, free) == _shorten_scalar(result.cells, free)
            checked += 1
    assert checked >= 5
