"""Map handling shared by the grid planners: hold a :class:`GridGraph`, apply changes to it."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from robot_core.planning.cells import value_traversable
from robot_core.planning.grid import Cell, GridGraph, PlannerConfig, value_penalty
from robot_core.planning.types import NoPath, NoPathReason, PlannerStats, check_endpoints


class GraphPlannerBase:
    """Owns the planning graph; subclasses react to edge changes in :meth:`_edges_changed`."""

    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.config = config if config is not None else PlannerConfig()
        self.graph: GridGraph | None = None
        self.stats = PlannerStats()

    def set_map(self, grid: npt.NDArray[np.generic]) -> None:
        """Replace the whole planning map (uint8 cost values, or bool with True = lethal)."""
        self.graph = GridGraph(grid, self.config)
        self._map_replaced()

    def update_cells(self, changes: Iterable[tuple[Cell, int]]) -> int:
        """Apply ``((row, col), new_map_value)`` changes; return how many cells changed."""
        graph = self._require_graph()
        unknown = self.config.unknown_is_traversable
        pending = [
            (cell, value_traversable(int(v), unknown), value_penalty(int(v))) for cell, v in changes
        ]
        changed = sum(
            1
            for cell, t, p in pending
            if graph.in_bounds(cell)
            and (graph.is_traversable(cell) != t or graph.pen[graph.index(cell)] != p)
        )
        touched = graph.apply_values(pending)
        if touched:
            self._edges_changed(touched)
        return changed

    def update_map(self, grid: npt.NDArray[np.generic]) -> int:
        """Diff a new planning map against the current one and apply the changes."""
        changed, touched = self._require_graph().apply_map(grid)
        if changed:
            self._edges_changed(set(touched.tolist()))
        return changed

    def _require_graph(self) -> GridGraph:
        if self.graph is None:
            raise RuntimeError("set_map() must be called before updating or planning")
        return self.graph

    def _refuse(self, start: Cell, goal: Cell) -> NoPath | None:
        graph = self.graph
        if graph is None:
            return NoPath(NoPathReason.NO_MAP, "no planning map has been set")
        s_in, g_in = graph.in_bounds(start), graph.in_bounds(goal)
        return check_endpoints(
            s_in,
            g_in,
            s_in and graph.is_traversable(start),
            g_in and graph.is_traversable(goal),
        )

    def _map_replaced(self) -> None:
        """Hook: the whole map was replaced."""

    def _edges_changed(self, touched: set[int]) -> None:
        """Hook: the adjacency lists of the flat cells in ``touched`` changed."""
