"""D* Lite and A* against an independent Dijkstra, plus the known D* Lite failure cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robot_core.errors import ConfigError
from robot_core.planning import (
    FREE,
    LETHAL,
    UNKNOWN,
    AStarPlanner,
    DStarLitePlanner,
    NoPath,
    NoPathReason,
    PathFound,
    PlannerConfig,
)
from robot_core.planning.grid import INF
from tests.planning.oracle import check_path, reference_cost


def PythonDStarLite(config: PlannerConfig | None = None) -> DStarLitePlanner:
    """The pure-Python D* Lite (the reference; its internals are what some tests inspect)."""
    return DStarLitePlanner(config, compiled=False)


# DStarLitePlanner runs the compiled hot loop where it was built (tests/planning/
# test_dstar_compiled.py checks it against the Python one), so both are run here.
PLANNERS = [DStarLitePlanner, PythonDStarLite, AStarPlanner]


@st.composite
def grids(draw: st.DrawFn, max_side: int = 12) -> np.ndarray:
    h = draw(st.integers(2, max_side))
    w = draw(st.integers(2, max_side))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    return np.where(rng.random((h, w)) < density, LETHAL, FREE).astype(np.uint8)


def _cell(draw: st.DrawFn, grid: np.ndarray) -> tuple[int, int]:
    return (draw(st.integers(0, grid.shape[0] - 1)), draw(st.integers(0, grid.shape[1] - 1)))


def _assert_optimal(result: object, grid: np.ndarray, start, goal) -> None:
    free = grid < LETHAL
    expected = reference_cost(free, start, goal)
    if expected is None:
        assert isinstance(result, NoPath), result
        return
    assert isinstance(result, PathFound), (result, expected)
    assert check_path(free, result.cells, start, goal) == result.cost == expected


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_static_cost_equals_dijkstra(data: st.DataObject) -> None:
    grid = data.draw(grids())
    start, goal = _cell(data.draw, grid), _cell(data.draw, grid)
    for cls in PLANNERS:
        planner = cls()
        planner.set_map(grid)
        _assert_optimal(planner.plan(start, goal), grid, start, goal)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_dstar_incremental_stays_optimal(data: st.DataObject) -> None:
    """Random cell changes and start moves (along the path or jumps), one D* Lite instance."""
    grid = data.draw(grids())
    start, goal = _cell(data.draw, grid), _cell(data.draw, grid)
    dstar = DStarLitePlanner()
    dstar.set_map(grid)
    for _ in range(data.draw(st.integers(1, 8))):
        result = dstar.plan(start, goal)
        _assert_optimal(result, grid, start, goal)
        n_changes = data.draw(st.integers(0, 6))
        changes = []
        for _ in range(n_changes):
            cell = _cell(data.draw, grid)
            value = data.draw(st.sampled_from([FREE, LETHAL]))
            grid[cell] = value
            changes.append((cell, value))
        if data.draw(st.booleans()):
            dstar.update_cells(changes)
        else:
            dstar.update_map(grid.copy())
        if isinstance(result, PathFound) and len(result.cells) > 1 and data.draw(st.booleans()):
            start = result.cells[data.draw(st.integers(1, len(result.cells) - 1))]
        elif data.draw(st.booleans()):
            start = _cell(data.draw, grid)
    _assert_optimal(dstar.plan(start, goal), grid, start, goal)
    assert dstar.stats.reinitialisations <= 1  # the goal never changed


def _assert_rhs_invariant(dstar: DStarLitePlanner) -> None:
    """rhs(u) = min over successors of c + g for every u != goal (the fast walk relies on it)."""
    graph = dstar.graph
    assert graph is not None
    for u in range(graph.size):
        if u == dstar._goal:
            continue
        best = min((c + dstar._g[v] for v, c in graph.adj[u] if dstar._g[v] < INF), default=INF)
        assert dstar._rhs[u] == min(best, INF), u


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_incremental_extraction_equals_full_walk(data: st.DataObject) -> None:
    """plan() joins the previous path and skips scans; it must return exactly the full walk."""
    grid = data.draw(grids(max_side=16))
    start, goal = _cell(data.draw, grid), _cell(data.draw, grid)
    cap = data.draw(st.sampled_from([0, 4, 9, 20]))
    dstar = PythonDStarLite(PlannerConfig(max_path_cells=cap))
    dstar.set_map(grid)
    for _ in range(data.draw(st.integers(1, 10))):
        result = dstar.plan(start, goal)
        if dstar.graph is not None and dstar._initialised and isinstance(result, PathFound):
            graph = dstar.graph
            assert result == dstar._extract(graph.index(start), graph.index(goal))
            _assert_rhs_invariant(dstar)
        elif isinstance(result, NoPath) and result.reason is NoPathReason.EXTRACTION_FAILED:
            assert dstar.graph is not None
            full = dstar._extract(dstar.graph.index(start), dstar.graph.index(goal))
            assert result == full
        changes = []
        for _ in range(data.draw(st.integers(0, 4))):
            cell = _cell(data.draw, grid)
            if cell == goal:
                continue
            changes.append((cell, data.draw(st.sampled_from([FREE, LETHAL]))))
        dstar.update_cells(changes)
        if isinstance(result, PathFound) and len(result.cells) > 1 and data.draw(st.booleans()):
            start = result.cells[data.draw(st.integers(0, min(3, len(result.cells) - 1)))]
        elif data.draw(st.booleans()):
            start = _cell(data.draw, grid)


def test_join_refused_when_the_spliced_path_would_exceed_the_cap() -> None:
    grid = np.zeros((1, 12), np.uint8)
    dstar = PythonDStarLite(PlannerConfig(max_path_cells=10))
    dstar.set_map(grid)
    first = dstar.plan((0, 2), (0, 11))
    assert isinstance(first, PathFound) and len(first.cells) == 10
    result = dstar.plan((0, 1), (0, 11))  # joins at (0, 3) but would be 11 cells
    assert isinstance(result, NoPath) and result.reason is NoPathReason.EXTRACTION_FAILED
    assert result == dstar._extract(1, 11)


def test_join_refused_when_the_tail_revisits_the_prefix() -> None:
    from robot_core.planning.dstar_lite import _Path

    grid = np.zeros((1, 8), np.uint8)
    dstar = PythonDStarLite()
    dstar.set_map(grid)
    assert isinstance(dstar.plan((0, 1), (0, 7)), PathFound)
    # A previous path whose tail after (0, 3) holds (0, 1), already in the new prefix.
    fake = _Path.build([2, 3, 1, 7], ((0, 2), (0, 3), (0, 1), (0, 7)), [0, 1000, 3000, 9000])
    result, path = dstar._walk(1, 7, fake, -1, fast=True)
    assert result == dstar._extract(1, 7)
    assert isinstance(result, PathFound) and path is not None and path.idx == list(range(1, 8))


def test_incremental_extraction_on_the_benchmark_scenario() -> None:
    """Full size, the robot walking along its path with blobs appearing ahead: every replan
    returns exactly what a full extraction returns."""
    from hexapod.benchmarks.planning import _disc, make_map

    rng = np.random.default_rng(3)
    grid = make_map(rng)
    start, goal = (5, 5), (194, 194)
    for cell in _disc(start, 4, 200) + _disc(goal, 4, 200):
        grid[cell] = FREE
    dstar = PythonDStarLite()
    dstar.set_map(grid)
    replans = 0
    for _ in range(25):
        result = dstar.plan(start, goal)
        if not isinstance(result, PathFound) or len(result.cells) < 25:
            break
        assert dstar.graph is not None
        assert result == dstar._extract(dstar.graph.index(start), dstar.graph.index(goal))
        replans += 1
        start = result.cells[3]
        ahead = result.cells[int(rng.integers(8, 25))]
        dstar.update_cells((c, LETHAL) for c in _disc(ahead, 2, 200) if c not in (start, goal))
    assert replans >= 10


def test_fast_adjacency_equals_reference_graph() -> None:
    """Interior fast path and border path give the reference edges, in _OFFSETS order."""
    from robot_core.planning.grid import _OFFSETS, GridGraph
    from tests.planning.oracle import reference_graph

    rng = np.random.default_rng(11)
    for _ in range(40):
        h, w = (int(x) for x in rng.integers(1, 12, 2))
        grid = np.where(rng.random((h, w)) < rng.random(), LETHAL, FREE).astype(np.uint8)
        graph = GridGraph(grid, PlannerConfig())
        for _ in range(3):  # incremental rebuilds must match a fresh build
            changes = [
                ((int(rng.integers(h)), int(rng.integers(w))), bool(rng.random() < 0.6))
                for _ in range(4)
            ]
            graph.apply_changes(changes)
            for (r, c), t in changes:
                grid[r, c] = FREE if t else LETHAL
        fresh = GridGraph(grid, PlannerConfig())
        assert graph.adj == fresh.adj
        assert (graph.mask == (grid < LETHAL)).all()
        ref = reference_graph(grid < LETHAL)
        order = {(dr, dc): k for k, (dr, dc, _) in enumerate(_OFFSETS)}
        for i, edges in enumerate(graph.adj):
            r, c = divmod(i, w)
            expected = (
                {(rr * w + cc, d["weight"]) for (rr, cc), d in ref[(r, c)].items()}
                if ((r, c) in ref)
                else set()
            )
            assert set(edges) == expected
            ranks = [order[(j // w - r, j % w - c)] for j, _ in edges]
            assert ranks == sorted(ranks)


def test_dstar_full_size_moving_robot_matches_astar() -> None:
    rng = np.random.default_rng(7)
    grid = np.where(rng.random((200, 200)) < 0.2, LETHAL, FREE).astype(np.uint8)
    start, goal = (2, 2), (197, 197)
    grid[start] = grid[goal] = FREE
    dstar, astar = DStarLitePlanner(), AStarPlanner()
    dstar.set_map(grid)
    astar.set_map(grid)
    incremental, scratch = 0, 0
    for step in range(10):
        result = dstar.plan(start, goal)
        reference = astar.plan(start, goal)
        if step > 0:
            incremental += dstar.stats.last_expansions
            scratch += astar.stats.last_expansions
        assert isinstance(result, PathFound) == isinstance(reference, PathFound)
        if not isinstance(result, PathFound):
            break
        assert isinstance(reference, PathFound) and result.cost == reference.cost
        start = result.cells[min(5, len(result.cells) - 1)]
        ahead = result.cells[min(15, len(result.cells) - 1)]
        changes = [
            ((ahead[0] + dr, ahead[1] + dc), LETHAL) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
        ]
        changes = [(c, v) for c, v in changes if 0 <= c[0] < 200 and 0 <= c[1] < 200 and c != goal]
        dstar.update_cells(changes)
        astar.update_cells(changes)
    assert dstar.stats.reinitialisations == 1
    assert 0 < incremental * 5 < scratch, "local changes must replan with far fewer expansions"


@pytest.mark.parametrize("cls", PLANNERS)
def test_one_cell_wall_with_gap(cls) -> None:
    grid = np.zeros((9, 9), np.uint8)
    grid[:, 4] = LETHAL
    grid[6, 4] = FREE
    planner = cls()
    planner.set_map(grid)
    result = planner.plan((1, 1), (1, 7))
    assert isinstance(result, PathFound) and (6, 4) in result.cells
    _assert_optimal(result, grid, (1, 1), (1, 7))


def test_one_cell_wall_added_then_opened_incrementally() -> None:
    """The 'false no path' bug: a one-cell wall appears, then a one-cell gap opens in it."""
    grid = np.zeros((10, 10), np.uint8)
    dstar = DStarLitePlanner()
    dstar.set_map(grid)
    start, goal = (5, 0), (5, 9)
    assert isinstance(dstar.plan(start, goal), PathFound)
    dstar.update_cells(((r, 5), LETHAL) for r in range(10))
    blocked = dstar.plan(start, goal)
    assert isinstance(blocked, NoPath) and blocked.reason is NoPathReason.UNREACHABLE
    dstar.update_cells([((0, 5), FREE)])
    grid[:, 5] = LETHAL
    grid[0, 5] = FREE
    result = dstar.plan(start, goal)
    _assert_optimal(result, grid, start, goal)
    assert isinstance(result, PathFound) and (0, 5) in result.cells


@pytest.mark.parametrize("cls", PLANNERS)
def test_diagonal_one_cell_wall_blocks(cls) -> None:
    """Corner-cutting policy: no diagonal step between two lethal orthogonal neighbours."""
    n = 8
    grid = np.zeros((n, n), np.uint8)
    for i in range(n):
        grid[i, n - 1 - i] = LETHAL
    planner = cls()
    planner.set_map(grid)
    result = planner.plan((0, 0), (n - 1, n - 1))
    assert isinstance(result, NoPath) and result.reason is NoPathReason.UNREACHABLE


@pytest.mark.parametrize("cls", PLANNERS)
def test_no_diagonal_past_a_single_lethal_corner(cls) -> None:
    grid = np.zeros((2, 2), np.uint8)
    grid[0, 1] = LETHAL
    planner = cls()
    planner.set_map(grid)
    result = planner.plan((0, 0), (1, 1))
    assert isinstance(result, PathFound)
    assert result.cells == ((0, 0), (1, 0), (1, 1)) and result.cost == 2000


def _pocket_grid() -> np.ndarray:
    grid = np.zeros((12, 12), np.uint8)
    grid[3:9, 3] = grid[3:9, 8] = LETHAL
    grid[3, 3:9] = grid[8, 3:9] = LETHAL
    return grid


@pytest.mark.parametrize("cls", PLANNERS)
@pytest.mark.parametrize(("start", "goal"), [((0, 0), (5, 5)), ((5, 5), (11, 11))])
def test_enclosed_pocket_is_unreachable(cls, start, goal) -> None:
    planner = cls()
    planner.set_map(_pocket_grid())
    result = planner.plan(start, goal)
    assert isinstance(result, NoPath) and result.reason is NoPathReason.UNREACHABLE


def test_pocket_opened_and_closed_incrementally() -> None:
    grid = _pocket_grid()
    dstar = DStarLitePlanner()
    dstar.set_map(grid)
    start, goal = (0, 0), (5, 5)
    assert isinstance(dstar.plan(start, goal), NoPath)
    grid[8, 6] = FREE
    assert dstar.update_map(grid.copy()) == 1
    _assert_optimal(dstar.plan(start, goal), grid, start, goal)
    grid[8, 6] = LETHAL
    dstar.update_cells([((8, 6), LETHAL)])
    assert isinstance(dstar.plan(start, goal), NoPath)


@pytest.mark.parametrize("cls", PLANNERS)
def test_typed_refusals(cls) -> None:
    grid = np.zeros((5, 5), np.uint8)
    grid[0, 0] = LETHAL
    grid[4, 4] = LETHAL
    planner = cls()
    assert planner.plan((1, 1), (2, 2)) == NoPath(
        NoPathReason.NO_MAP, "no planning map has been set"
    )
    planner.set_map(grid)
    cases = {
        ((0, 0), (2, 2)): NoPathReason.START_OCCUPIED,
        ((2, 2), (4, 4)): NoPathReason.GOAL_OCCUPIED,
        ((-1, 2), (2, 2)): NoPathReason.START_OUT_OF_MAP,
        ((2, 2), (2, 5)): NoPathReason.GOAL_OUT_OF_MAP,
    }
    for (s, g), reason in cases.items():
        result = planner.plan(s, g)
        assert isinstance(result, NoPath) and result.reason is reason
    assert planner.plan((2, 2), (2, 2)) == PathFound(((2, 2),), 0)


@pytest.mark.parametrize("cls", PLANNERS)
def test_unknown_cells_follow_the_parameter(cls) -> None:
    grid = np.zeros((5, 5), np.uint8)
    grid[:, 2] = UNKNOWN
    through = cls()
    through.set_map(grid)
    assert isinstance(through.plan((2, 0), (2, 4)), PathFound)
    careful = cls(PlannerConfig(unknown_is_traversable=False))
    careful.set_map(grid)
    assert isinstance(careful.plan((2, 0), (2, 4)), NoPath)


def test_bool_map_means_true_is_lethal() -> None:
    grid = np.zeros((4, 4), bool)
    grid[:, 1] = True
    dstar = DStarLitePlanner()
    dstar.set_map(grid)
    assert isinstance(dstar.plan((0, 0), (0, 3)), NoPath)


def test_goal_change_reinitialises() -> None:
    grid = np.zeros((10, 10), np.uint8)
    dstar = DStarLitePlanner()
    dstar.set_map(grid)
    dstar.plan((0, 0), (9, 9))
    dstar.plan((1, 1), (9, 9))
    assert dstar.stats.reinitialisations == 1 and dstar.km > 0
    result = dstar.plan((1, 1), (0, 9))
    assert dstar.stats.reinitialisations == 2 and dstar.km == 0
    _assert_optimal(result, grid, (1, 1), (0, 9))


def test_extraction_cap_reports_instead_of_looping() -> None:
    grid = np.zeros((1, 30), np.uint8)
    dstar = DStarLitePlanner(PlannerConfig(max_path_cells=10))
    dstar.set_map(grid)
    result = dstar.plan((0, 0), (0, 29))
    assert isinstance(result, NoPath) and result.reason is NoPathReason.EXTRACTION_FAILED


@pytest.mark.timeout(10)
def test_extraction_refuses_two_cell_oscillation() -> None:
    """Corrupt g so that two cells point at each other: extraction must stop and say so.

    The cap is set out of reach, so only the revisit guard can stop the oscillation.
    """
    grid = np.zeros((1, 6), np.uint8)
    dstar = PythonDStarLite(PlannerConfig(max_path_cells=10**9))
    dstar.set_map(grid)
    assert isinstance(dstar.plan((0, 0), (0, 5)), PathFound)
    # cells 1 and 2 each look best to the other; cell 3 looks worse than both.
    dstar._g[1], dstar._g[2], dstar._g[3] = 10, 10, 10**6
    result = dstar._extract(1, 5)
    assert isinstance(result, NoPath) and result.reason is NoPathReason.EXTRACTION_FAILED
    assert "stuck" in result.detail


def test_config_validation() -> None:
    with pytest.raises(ConfigError):
        PlannerConfig(max_path_cells=-1)


def test_map_codes_match_mapping_and_margin_is_lethal() -> None:
    from robot_core.mapping import PlanCell, is_blocked
    from robot_core.planning import MARGIN
    from robot_core.planning.cells import PlanCell as TheOneDefinition
    from robot_core.planning.cells import traversable_mask

    assert PlanCell is TheOneDefinition
    codes = np.array([[FREE, 100, MARGIN, LETHAL, UNKNOWN]], dtype=np.uint8)
    # the navigator's blocked rule is the planner's traversable rule, negated
    assert (is_blocked(codes) == ~traversable_mask(codes, True)).all()
    assert is_blocked(codes).tolist() == [[False, False, True, True, False]]

    assert (FREE, MARGIN, LETHAL, UNKNOWN) == (
        PlanCell.FREE,
        PlanCell.MARGIN,
        PlanCell.OBSTACLE,
        PlanCell.UNKNOWN,
    )
    for value, passable in ((FREE, True), (100, True), (MARGIN, False), (LETHAL, False)):
        grid = np.zeros((3, 3), np.uint8)
        grid[:, 1] = value
        planner = DStarLitePlanner()
        planner.set_map(grid)
        assert isinstance(planner.plan((1, 0), (1, 2)), PathFound) == passable, value
