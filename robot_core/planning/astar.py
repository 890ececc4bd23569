"""A* from scratch on the planning map: the reference and benchmark baseline for D* Lite.

Same graph, integer costs and octile heuristic as :mod:`robot_core.planning.dstar_lite`, so the
two return paths of equal cost. Ties on ``f`` prefer the larger ``g`` (the vertex nearer the
goal), which expands fewer vertices on open maps.
"""

from __future__ import annotations

import heapq

from robot_core.planning.base import GraphPlannerBase
from robot_core.planning.grid import DIAGONAL_COST, INF, ORTHOGONAL_COST, Cell
from robot_core.planning.types import NoPath, NoPathReason, PathFound, PlanResult

_DIAG_EXTRA = DIAGONAL_COST - ORTHOGONAL_COST


class AStarPlanner(GraphPlannerBase):
    """A* search, recomputed from nothing on every :meth:`plan` call."""

    def plan(self, start: Cell, goal: Cell) -> PlanResult:
        """Shortest 8-connected path from ``start`` to ``goal`` (cells ``(row, col)``)."""
        refusal = self._refuse(start, goal)
        self.stats.plans += 1
        self.stats.last_expansions = 0
        if refusal is not None:
            return refusal
        graph = self._require_graph()
        w = graph.width
        adj = graph.adj
        s = graph.index(start)
        t = graph.index(goal)
        gr, gc = goal
        g: dict[int, int] = {s: 0}
        parent: dict[int, int] = {s: -1}
        closed: set[int] = set()

        def h(i: int) -> int:
            r, c = divmod(i, w)
            dr = r - gr if r > gr else gr - r
            dc = c - gc if c > gc else gc - c
            return (
                ORTHOGONAL_COST * dr + _DIAG_EXTRA * dc
                if dr > dc
                else ORTHOGONAL_COST * dc + _DIAG_EXTRA * dr
            )

        # Heap entries (f, -g, index): ties on f go to the larger g.
        heap: list[tuple[int, int, int]] = [(h(s), 0, s)]
        expansions = 0
        found = False
        while heap:
            _, neg_gu, u = heapq.heappop(heap)
            if u in closed:
                continue
            gu = -neg_gu
            if gu != g[u]:
                continue
            closed.add(u)
            expansions += 1
            if u == t:
                found = True
                break
            for v, cost in adj[u]:
                nv = gu + cost
                if nv < g.get(v, INF):
                    g[v] = nv
                    parent[v] = u
                    heapq.heappush(heap, (nv + h(v), -nv, v))
        self.stats.last_expansions = expansions
        self.stats.expansions += expansions
        if not found:
            return NoPath(NoPathReason.UNREACHABLE, f"no path from {start} to {goal}")
        path: list[Cell] = []
        i = t
        while i != -1:
            path.append(graph.cell(i))
            i = parent[i]
        path.reverse()
        return PathFound(tuple(path), g[t])
