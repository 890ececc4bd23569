"""A whole new map taken at once (``GridGraph.apply_map``, what ``update_map`` runs) leaves the
graph exactly as the cell-by-cell path does (``diff`` + ``apply_values``), and says the same
changed count and touched cells: on random maps and frame sequences, map borders included,
with the adjacency lists built (so their rebuild is compared too)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.planning import FREE, LETHAL, UNKNOWN, DStarLitePlanner, PlannerConfig
from robot_core.planning.cells import traversable_mask
from robot_core.planning.grid import GridGraph, cell_penalties

CONFIG = PlannerConfig()


def _random_map(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    values = rng.choice(np.array([FREE, LETHAL, UNKNOWN], np.uint8), size=(h, w), p=[0.7, 0.2, 0.1])
    costly = (rng.random((h, w)) < 0.3) & (values == FREE)
    values[costly] = rng.integers(1, 253, size=int(costly.sum()))
    return values


def _next_frame(rng: np.random.Generator, grid: np.ndarray) -> np.ndarray:
    """A blob re-valued (an obstacle seen, its inflation redrawn), and now and then a border."""
    out = grid.copy()
    h, w = grid.shape
    r, c = int(rng.integers(h)), int(rng.integers(w))
    rr, cc = slice(max(r - 2, 0), r + 3), slice(max(c - 2, 0), c + 3)
    out[rr, cc] = rng.choice(
        np.array([FREE, 40, 200, LETHAL, UNKNOWN], np.uint8), out[rr, cc].shape
    )
    if rng.random() < 0.3:
        out[:, -1] = rng.choice(np.array([FREE, LETHAL], np.uint8), h)
    return out


def _cellwise(graph: GridGraph, grid: np.ndarray) -> tuple[int, set[int]]:
    """The reference: the changed cells one by one, as update_map did before apply_map."""
    changed = graph.diff(grid)
    mask = traversable_mask(grid, CONFIG.unknown_is_traversable)
    pen = cell_penalties(grid)
    touched = graph.apply_values((cell, bool(mask[cell]), int(pen[cell])) for cell in changed)
    return len(changed), touched


def _same_graph(a: GridGraph, b: GridGraph) -> None:
    assert np.array_equal(a.mask, b.mask) and np.array_equal(a.penalty, b.penalty)
    assert a.trav == b.trav and a.pen == b.pen
    assert a.adj == b.adj


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), h=st.integers(1, 14), w=st.integers(1, 14))
def test_apply_map_equals_the_cell_by_cell_path(seed: int, h: int, w: int) -> None:
    rng = np.random.default_rng(seed)
    grid = _random_map(rng, h, w)
    reference, fast = GridGraph(grid, CONFIG), GridGraph(grid, CONFIG)
    assert reference.adj == fast.adj  # built: every apply below rebuilds lists too
    for _ in range(8):
        grid = _next_frame(rng, grid)
        want_changed, want_touched = _cellwise(reference, grid)
        changed, touched = fast.apply_map(grid.copy())
        assert changed == want_changed
        assert set(touched.tolist()) == want_touched
        assert list(touched) == sorted(touched.tolist())
        _same_graph(reference, fast)


def test_an_unchanged_map_changes_nothing_and_a_new_shape_is_refused() -> None:
    grid = _random_map(np.random.default_rng(0), 20, 30)
    graph = GridGraph(grid, CONFIG)
    changed, touched = graph.apply_map(grid.copy())
    assert changed == 0 and touched.size == 0
    with pytest.raises(ValueError, match="map shape changed"):
        graph.apply_map(grid[:, :-1])
    # A bool map after a uint8 one (True = lethal) is classified in whole, not diffed raw.
    reference = GridGraph(grid, CONFIG)
    want = _cellwise(reference, grid >= LETHAL)
    changed, touched = graph.apply_map(grid >= LETHAL)
    assert (changed, set(touched.tolist())) == want and changed > 0
    _same_graph(reference, graph)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_cells_set_one_by_one_between_frames_are_not_lost(seed: int) -> None:
    """update_cells between two frames: the next frame must still be applied in full where it
    differs from the graph, even where its raw value equals the last frame's."""
    rng = np.random.default_rng(seed)
    grid = _random_map(rng, 12, 12)
    reference, fast = GridGraph(grid, CONFIG), GridGraph(grid, CONFIG)
    for _ in range(6):
        cells = [((int(rng.integers(12)), int(rng.integers(12))), bool(rng.random() < 0.5), 0)
                 for _ in range(5)]  # fmt: skip
        assert reference.apply_values(cells) == fast.apply_values(cells)
        grid = _next_frame(rng, grid) if rng.random() < 0.5 else grid.copy()
        want = _cellwise(reference, grid)
        changed, touched = fast.apply_map(grid.copy())
        assert (changed, set(touched.tolist())) == want
        _same_graph(reference, fast)


def test_update_map_counts_and_replans_as_before() -> None:
    """Through the planner: D* Lite fed whole frames by update_map plans what a fresh D* Lite
    plans on the last frame (and the count is the cells that differ)."""
    rng = np.random.default_rng(7)
    grid = np.full((40, 40), FREE, np.uint8)
    dstar = DStarLitePlanner(CONFIG)
    dstar.set_map(grid)
    start, goal = (2, 2), (37, 37)
    for _ in range(12):
        new = _next_frame(rng, grid)
        new[start], new[goal] = FREE, FREE
        old_mask, new_mask = (
            traversable_mask(g, CONFIG.unknown_is_traversable) for g in (grid, new)
        )
        differs = int(
            np.count_nonzero((old_mask != new_mask) | (cell_penalties(grid) != cell_penalties(new)))
        )
        assert dstar.update_map(new) == differs
        grid = new
        fresh = DStarLitePlanner(CONFIG)
        fresh.set_map(grid)
        incremental, scratch = dstar.plan(start, goal), fresh.plan(start, goal)
        assert type(incremental) is type(scratch)
        if hasattr(scratch, "cost"):
            assert incremental.cost == scratch.cost  # type: ignore[union-attr]
