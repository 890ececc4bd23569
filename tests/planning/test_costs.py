"""Inflation costs in the planners: integer edge costs, optimal against Dijkstra, incremental."""

from __future__ import annotations

import networkx as nx
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robot_core.mapping import MappingConfig, OccupancyMap, planning_map
from robot_core.mapping.costmap import cell_shares
from robot_core.planning import LETHAL, AStarPlanner, DStarLitePlanner, PathFound, PlannerConfig

Cell = tuple[int, int]


def _dijkstra_cost(grid: np.ndarray, weight: int, start: Cell, goal: Cell) -> int | None:
    """Reference written independently of robot_core's graph: penalty v in 1..252 per cell."""
    h, w = grid.shape
    free = grid < 253
    pen = np.where((grid > 0) & (grid < 253), grid, 0).astype(int)
    g = nx.Graph()
    for r in range(h):
        for c in range(w):
            if not free[r, c]:
                continue
            g.add_node((r, c))
            for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                rr, cc = r + dr, c + dc
                if not (0 <= rr < h and 0 <= cc < w) or not free[rr, cc]:
                    continue
                if dr and dc and not (free[rr, c] and free[r, cc]):
                    continue
                base = 1414 if dr and dc else 1000
                extra = base * weight * (pen[r, c] + pen[rr, cc]) // 504
                g.add_edge((r, c), (rr, cc), weight=base + extra)
    if not (free[start] and free[goal]):
        return None
    try:
        return int(nx.dijkstra_path_length(g, start, goal, weight="weight"))
    except nx.NetworkXNoPath:
        return None


@st.composite
def cost_grids(draw: st.DrawFn) -> np.ndarray:
    h, w = draw(st.integers(2, 10)), draw(st.integers(2, 10))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    grid = rng.integers(0, 253, (h, w)).astype(np.uint8)
    grid[rng.random((h, w)) < 0.4] = 0
    grid[rng.random((h, w)) < 0.2] = LETHAL
    return grid


def _cell(draw: st.DrawFn, grid: np.ndarray) -> Cell:
    return (draw(st.integers(0, grid.shape[0] - 1)), draw(st.integers(0, grid.shape[1] - 1)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_costed_plans_are_optimal_and_stay_so_incrementally(data: st.DataObject) -> None:
    grid = data.draw(cost_grids())
    start, goal = _cell(data.draw, grid), _cell(data.draw, grid)
    cfg = PlannerConfig(cost_weight=3)
    dstar = DStarLitePlanner(cfg)
    dstar.set_map(grid)
    for _ in range(data.draw(st.integers(1, 4))):
        result = dstar.plan(start, goal)
        want = _dijkstra_cost(grid, 3, start, goal)
        assert (result.cost if isinstance(result, PathFound) else None) == want
        astar = AStarPlanner(cfg)
        astar.set_map(grid)
        again = astar.plan(start, goal)
        assert (again.cost if isinstance(again, PathFound) else None) == want
        changes = []
        for _ in range(data.draw(st.integers(0, 5))):
            cell = _cell(data.draw, grid)
            value = data.draw(st.sampled_from([0, 40, 200, 252, int(LETHAL)]))
            grid[cell] = value
            changes.append((cell, value))
        if data.draw(st.booleans()):
            dstar.update_cells(changes)
        else:
            dstar.update_map(grid.copy())
    final = dstar.plan(start, goal)
    assert (final.cost if isinstance(final, PathFound) else None) == _dijkstra_cost(
        grid, 3, start, goal
    )


def _clearance_cells(path: tuple[Cell, ...], obstacle: np.ndarray) -> float:
    pts = np.argwhere(obstacle)
    return min(float(np.min(np.hypot(*(pts - np.array(c)).T))) for c in path)


def test_costs_keep_the_path_clear_of_an_obstacle_where_there_is_room() -> None:
    occ = OccupancyMap()
    occ.log_odds[:, :] = -2.0  # all seen free
    occ.log_odds[196:204, 196:204] = 2.0  # a 0.4 m box at the centre
    plan = planning_map(occ, MappingConfig(shadow_depth_m=0.0))
    obstacle = plan == 254
    start, goal = (100, 85), (100, 115)  # straight through the box: must go round
    with_costs = DStarLitePlanner(PlannerConfig(cost_weight=3))
    with_costs.set_map(plan)
    without = DStarLitePlanner(PlannerConfig(cost_weight=0))  # control: lethal/free only
    without.set_map(plan)
    a, b = with_costs.plan(start, goal), without.plan(start, goal)
    assert isinstance(a, PathFound) and isinstance(b, PathFound)
    assert _clearance_cells(a.cells, obstacle) >= _clearance_cells(b.cells, obstacle) + 1.0
    shares = cell_shares(plan)
    assert abs(sum(shares.values()) - 1.0) < 1e-9 and shares["costly"] > 0
