"""The compiled D* Lite hot loop gives exactly what the pure-Python reference gives.

Same inputs (maps, whole-map diffs and cell changes, start moves along the path, goal changes,
extraction caps) → the same results (cells, costs, NoPath reasons and texts), the same
expansion counts and the same k_m, step by step.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robot_core.planning import FREE, LETHAL, UNKNOWN, DStarLitePlanner, PathFound, PlannerConfig
from robot_core.planning import dstar_lite as dstar_module

needs_compiled = pytest.mark.skipif(
    not dstar_module.COMPILED_AVAILABLE,
    reason="the C hot loop was not built (no compiler at install time)",
)


class Pair:
    """One compiled and one pure-Python planner fed the same calls; every answer compared."""

    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.c = DStarLitePlanner(config, compiled=True)
        self.py = DStarLitePlanner(config, compiled=False)

    def set_map(self, grid: np.ndarray) -> None:
        self.c.set_map(grid)
        self.py.set_map(grid)

    def update_map(self, grid: np.ndarray) -> None:
        assert self.c.update_map(grid.copy()) == self.py.update_map(grid.copy())

    def update_cells(self, changes: list[tuple[tuple[int, int], int]]) -> None:
        assert self.c.update_cells(changes) == self.py.update_cells(changes)

    def plan(self, start: tuple[int, int], goal: tuple[int, int]) -> object:
        a, b = self.c.plan(start, goal), self.py.plan(start, goal)
        assert a == b, (start, goal)
        assert self.c.stats.last_expansions == self.py.stats.last_expansions
        assert self.c.stats.reinitialisations == self.py.stats.reinitialisations
        assert self.c.km == self.py.km
        return a


@st.composite
def grids(draw: st.DrawFn, max_side: int = 16) -> np.ndarray:
    h, w = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    values = rng.choice(np.array([FREE, LETHAL, UNKNOWN], np.uint8), size=(h, w),
                        p=[1 - density, density * 0.8, density * 0.2])  # fmt: skip
    if draw(st.booleans()):  # costly cells (1..252, the costmap's inflation)
        costly = rng.random((h, w)) < 0.3
        values[costly & (values == FREE)] = rng.integers(1, 253, size=(h, w))[
            costly & (values == FREE)
        ].astype(np.uint8)
    return values


def _cell(draw: st.DrawFn, grid: np.ndarray) -> tuple[int, int]:
    return (draw(st.integers(0, grid.shape[0] - 1)), draw(st.integers(0, grid.shape[1] - 1)))


@needs_compiled
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_same_answers_as_python_on_random_change_sequences(data: st.DataObject) -> None:
    grid = data.draw(grids())
    cap = data.draw(st.sampled_from([0, 5, 12]))
    unknown_ok = data.draw(st.booleans())
    weight = data.draw(st.sampled_from([0, 3, 7]))
    config = PlannerConfig(
        unknown_is_traversable=unknown_ok, max_path_cells=cap, cost_weight=weight
    )
    pair = Pair(config)
    pair.set_map(grid)
    start, goal = _cell(data.draw, grid), _cell(data.draw, grid)
    for _ in range(data.draw(st.integers(1, 10))):
        result = pair.plan(start, goal)
        for _ in range(data.draw(st.integers(0, 6))):
            grid[_cell(data.draw, grid)] = data.draw(
                st.sampled_from([FREE, 40, 200, LETHAL, UNKNOWN])
            )
        if data.draw(st.booleans()):
            pair.update_map(grid)  # whole frame, as the navigator hands it
        else:
            pair.update_cells([((r, c), int(grid[r, c])) for r in range(grid.shape[0])
                               for c in range(grid.shape[1])])  # fmt: skip
        if isinstance(result, PathFound) and len(result.cells) > 1 and data.draw(st.booleans()):
            start = result.cells[data.draw(st.integers(1, len(result.cells) - 1))]
        elif data.draw(st.booleans()):
            start = _cell(data.draw, grid)
        if data.draw(st.integers(0, 5)) == 0:
            goal = _cell(data.draw, grid)  # a new goal re-initialises both
    pair.plan(start, goal)


@needs_compiled
def test_same_answers_on_a_full_size_walk_with_obstacles_appearing() -> None:
    """200 × 200, the robot walking its path while discs appear ahead (the benchmark's
    pattern), whole-map diffs: every replan identical, and the compiled search really ran."""
    from hexapod.benchmarks.planning import _disc, make_map

    rng = np.random.default_rng(5)
    grid = make_map(rng)
    start, goal = (5, 5), (194, 194)
    for cell in _disc(start, 4, 200) + _disc(goal, 4, 200):
        grid[cell] = FREE
    pair = Pair()
    pair.set_map(grid)
    replans = 0
    for _ in range(30):
        result = pair.plan(start, goal)
        if not isinstance(result, PathFound) or len(result.cells) < 25:
            break
        replans += 1
        start = result.cells[3]
        for cell in _disc(result.cells[int(rng.integers(8, 25))], 2, 200):
            if cell not in (start, goal):
                grid[cell] = LETHAL
        pair.update_map(grid)
    assert replans >= 10
    assert pair.c.stats.expansions == pair.py.stats.expansions > 0


def test_compiled_true_without_the_build_says_so(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(dstar_module, "COMPILED_AVAILABLE", False)
    with pytest.raises(RuntimeError, match="was not built"):
        DStarLitePlanner(compiled=True)
    assert DStarLitePlanner(compiled=None).compiled is False  # the fallback, silently


@needs_compiled
def test_the_default_is_the_compiled_loop_where_built() -> None:
    assert DStarLitePlanner().compiled is True
