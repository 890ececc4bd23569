"""Independent reference for the planner tests: Dijkstra (networkx) on a graph built here."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np

Cell = tuple[int, int]


def reference_graph(free: np.ndarray) -> nx.Graph:
    """8-connected graph of ``free`` cells, no diagonal past a blocked orthogonal cell."""
    h, w = free.shape
    graph = nx.Graph()
    for r in range(h):
        for c in range(w):
            if not free[r, c]:
                continue
            graph.add_node((r, c))
            for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                rr, cc = r + dr, c + dc
                if not (0 <= rr < h and 0 <= cc < w) or not free[rr, cc]:
                    continue
                if dr and dc and not (free[rr, c] and free[r, cc]):
                    continue
                graph.add_edge((r, c), (rr, cc), weight=1414 if dr and dc else 1000)
    return graph


def reference_cost(free: np.ndarray, start: Cell, goal: Cell) -> int | None:
    """Optimal path cost, or ``None`` if there is no path (or an endpoint is blocked)."""
    if not (free[start] and free[goal]):
        return None
    try:
        return int(nx.dijkstra_path_length(reference_graph(free), start, goal, weight="weight"))
    except nx.NetworkXNoPath:
        return None


def check_path(free: np.ndarray, cells: tuple[Cell, ...], start: Cell, goal: Cell) -> int:
    """Assert ``cells`` is a valid 8-connected path; return its cost."""
    assert cells[0] == start and cells[-1] == goal
    assert len(set(cells)) == len(cells), "path revisits a cell"
    cost = 0
    for (r0, c0), (r1, c1) in itertools.pairwise(cells):
        dr, dc = r1 - r0, c1 - c0
        assert max(abs(dr), abs(dc)) == 1, f"step {(r0, c0)}->{(r1, c1)} is not a grid move"
        assert free[r1, c1], f"path enters lethal cell {(r1, c1)}"
        if dr and dc:
            assert free[r0 + dr, c0] and free[r0, c0 + dc], "diagonal cuts a lethal corner"
            cost += 1414
        else:
            cost += 1000
    return cost
