"""The planning map as a graph: cost constants, traversability and the 8-connected edges.

Cells are ``(row, col)`` index pairs of the planning-map array, ``grid[row, col]`` (200 × 200 at
0.1 m in the robot, thesis 3.10; mapping's map is indexed ``plan[ix, iy]``, so there a cell is
``(ix, iy)``). Grid ↔ world conversion belongs to mapping. Internally a cell is the flat index
``row * width + col``. Nothing here depends on which array axis is world x.

Edge costs are integers: 1000 for an orthogonal step and 1414 for a diagonal one (one cell is
0.1 m, so 1000 cost units are one cell side). Integer costs make ties exact: float sums such as
``0.1 + 0.2`` tie-break differently depending on the order of additions, which makes D* Lite's
path extraction wander. The heuristic is the integer octile distance
``1000·max(|Δr|, |Δc|) + 414·min(|Δr|, |Δc|)``: admissible and consistent for these costs.

Corner cutting: a diagonal step is allowed only when *both* orthogonal cells it passes between
are traversable, so a path never touches a lethal cell, not even at its corner. This also means a
diagonal line of single lethal cells is a wall.

Cell costs (Nav2-style inflation, :mod:`robot_core.mapping.costmap`): a traversable map value
``v`` in 1…252 is a penalty; an edge between cells with values ``a`` and ``b`` costs
``base + base · cost_weight · (a + b) // (2 · 252)`` — still an integer, never below ``base``
(so the octile heuristic stays admissible), and the same both ways.

The graph is symmetric (an edge u→v exists iff v→u exists, with the same cost), so predecessors
equal successors.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.planning.cells import PlanCell, traversable_mask

FREE = PlanCell.FREE
"""Planning-map value of a free cell. Values ``FREE ≤ v < MARGIN`` are traversable."""
MARGIN = PlanCell.MARGIN
"""Planning-map value of a safety-margin cell around an obstacle (thesis Fig. 3.9): lethal."""
LETHAL = PlanCell.OBSTACLE
"""Planning-map value of an obstacle cell: lethal (never traversed), like every v ≥ MARGIN."""
UNKNOWN = PlanCell.UNKNOWN
"""Planning-map value of a never-observed cell; traversable iff ``unknown_is_traversable``."""

ORTHOGONAL_COST = 1000
DIAGONAL_COST = 1414
INF = 1 << 40
"""Integer infinity for path costs (larger than any finite path cost on any practical map)."""

Cell = tuple[int, int]
"""A planning-map cell ``(row, col)``."""

_OFFSETS: tuple[tuple[int, int, int], ...] = (
    (-1, 0, ORTHOGONAL_COST),
    (1, 0, ORTHOGONAL_COST),
    (0, -1, ORTHOGONAL_COST),
    (0, 1, ORTHOGONAL_COST),
    (-1, -1, DIAGONAL_COST),
    (-1, 1, DIAGONAL_COST),
    (1, -1, DIAGONAL_COST),
    (1, 1, DIAGONAL_COST),
)


@dataclass(frozen=True)
class PlannerConfig:
    """Parameters shared by every grid planner.

    ``unknown_is_traversable``: plan through never-seen cells (the thesis does: the robot plans
    into unseen space and replans when the camera shows an obstacle there).
    ``max_path_cells``: cap on path extraction; 0 means ``width · height`` (a simple path can
    never be longer than the number of cells).
    """

    unknown_is_traversable: bool = True
    max_path_cells: int = 0
    cost_weight: int = 3
    """An edge between two cells of the highest cost (252) costs ``1 + cost_weight`` times its
    length; 0 plans on lethal/free only."""
    shortcut_max_cost: int = 100
    """Any-angle shortening may cut across cells up to this cost (and the grid path's own
    cells), so a shortcut does not undo the clearance the costs bought."""

    def __post_init__(self) -> None:
        if self.max_path_cells < 0:
            raise ConfigError("planner.max_path_cells must be >= 0 (0 = number of cells)")
        if self.cost_weight < 0:
            raise ConfigError("planner.cost_weight must be >= 0")
        if not 0 <= self.shortcut_max_cost < MARGIN:
            raise ConfigError("planner.shortcut_max_cost must be in 0..252")


_COST_DEN = 2 * (int(MARGIN) - 1)


def cell_penalties(grid: npt.NDArray[np.generic]) -> npt.NDArray[np.int64]:
    """Per cell its cost value (1…252) if it has one, else 0 (free, lethal, unknown, bool maps)."""
    if grid.dtype == np.bool_:
        return np.zeros(grid.shape, dtype=np.int64)
    values = grid.astype(np.int64)
    return np.where((values > FREE) & (values < MARGIN), values, 0)


def value_penalty(value: int) -> int:
    """:func:`cell_penalties` of one map value."""
    return value if FREE < value < MARGIN else 0


def edge_cost(base: int, weight: int, pen_a: int, pen_b: int) -> int:
    """Integer cost of an edge of length ``base`` between cells of penalties ``pen_a``/``pen_b``."""
    return base + (base * weight * (pen_a + pen_b)) // _COST_DEN


def octile(r0: int, c0: int, r1: int, c1: int) -> int:
    """Integer octile distance between two cells, in cost units (1000 per cell side)."""
    dr = abs(r0 - r1)
    dc = abs(c0 - c1)
    if dr > dc:
        return ORTHOGONAL_COST * dr + (DIAGONAL_COST - ORTHOGONAL_COST) * dc
    return ORTHOGONAL_COST * dc + (DIAGONAL_COST - ORTHOGONAL_COST) * dr


def _blocks(idx: npt.NDArray[np.intp], height: int, width: int) -> npt.NDArray[np.intp]:
    """The flat cells of the 3 × 3 blocks around the flat cells ``idx``, clipped to the map,
    sorted and unique: the cells whose edges change when ``idx`` change."""
    rows, cols = np.divmod(idx, width)
    r = (rows[:, None] + np.array([-1, -1, -1, 0, 0, 0, 1, 1, 1])).reshape(-1)
    c = (cols[:, None] + np.array([-1, 0, 1, -1, 0, 1, -1, 0, 1])).reshape(-1)
    inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
    return np.unique(r[inside] * width + c[inside])


class GridGraph:
    """Traversability plus precomputed adjacency lists of the 8-connected planning map.

    ``adj[i]`` lists ``(j, cost)`` for every edge out of flat cell ``i`` under the
    corner-cutting rule above; it is empty for a lethal cell. A change of one cell changes the
    edges of that cell and of its 8 neighbours only (diagonals between two neighbours pass its
    corner), so :meth:`apply_changes` rebuilds at most 9 lists per changed cell. The lists are
    built on first use of :attr:`adj` (the compiled D* Lite generates edges itself and never
    pays for them); until then only ``trav``, ``pen`` and the arrays are kept.
    """

    def __init__(self, grid: npt.NDArray[np.generic], config: PlannerConfig) -> None:
        self.config = config
        mask = traversable_mask(grid, config.unknown_is_traversable)
        self.height, self.width = (int(mask.shape[0]), int(mask.shape[1]))
        self.size = self.height * self.width
        self.mask = mask.copy()
        self.trav: list[bool] = mask.ravel().tolist()
        self.penalty = cell_penalties(grid)
        self._frame: npt.NDArray[np.generic] | None = grid.copy()
        """The map values the graph was last set from in whole (None once single cells were
        set): :meth:`apply_map` diffs a new frame's raw values against it first."""
        self.pen: list[int] = self.penalty.ravel().tolist()
        self._adj: list[list[tuple[int, int]]] | None = None

    @property
    def adj(self) -> list[list[tuple[int, int]]]:
        """``adj[i]``: the ``(j, cost)`` edges out of flat cell ``i`` (built on first use)."""
        if self._adj is None:
            self._adj = [[] for _ in range(self.size)]
            self._rebuild(range(self.size))
        return self._adj

    def _rebuild(self, cells: Iterable[int]) -> None:
        """Recompute ``adj`` of the flat ``cells`` from ``trav``."""
        trav, adj, pen = self.trav, self._adj, self.pen
        assert adj is not None
        w, h = self.width, self.height
        orth, diag = ORTHOGONAL_COST, DIAGONAL_COST
        weight = self.config.cost_weight
        ow, dw, den = orth * weight, diag * weight, _COST_DEN
        last_r, last_c = h - 1, w - 1
        for i in cells:
            if not trav[i]:
                adj[i] = []
                continue
            r, c = divmod(i, w)
            if 0 < r < last_r and 0 < c < last_c:
                # Interior cell: no bounds checks; same edge order as _OFFSETS (N, S, W, E, NW,
                # NE, SW, SE), which path extraction's tie-breaking depends on.
                n, s, west, e = i - w, i + w, i - 1, i + 1
                tn, ts, tw, te = trav[n], trav[s], trav[west], trav[e]
                out: list[tuple[int, int]] = []
                pi = pen[i]
                if tn:
                    out.append((n, orth + (ow * (pi + pen[n])) // den))
                if ts:
                    out.append((s, orth + (ow * (pi + pen[s])) // den))
                if tw:
                    out.append((west, orth + (ow * (pi + pen[west])) // den))
                if te:
                    out.append((e, orth + (ow * (pi + pen[e])) // den))
                if tn:
                    if tw and trav[n - 1]:
                        out.append((n - 1, diag + (dw * (pi + pen[n - 1])) // den))
                    if te and trav[n + 1]:
                        out.append((n + 1, diag + (dw * (pi + pen[n + 1])) // den))
                if ts:
                    if tw and trav[s - 1]:
                        out.append((s - 1, diag + (dw * (pi + pen[s - 1])) // den))
                    if te and trav[s + 1]:
                        out.append((s + 1, diag + (dw * (pi + pen[s + 1])) // den))
                adj[i] = out
                continue
            out = []
            for dr, dc, cost in _OFFSETS:
                rr, cc = r + dr, c + dc
                if not (0 <= rr < h and 0 <= cc < w):
                    continue
                j = rr * w + cc
                if not trav[j]:
                    continue
                if dr and dc and not (trav[rr * w + c] and trav[r * w + cc]):
                    continue
                out.append((j, edge_cost(cost, weight, pen[i], pen[j])))
            adj[i] = out

    def in_bounds(self, cell: Cell) -> bool:
        """Whether ``cell`` lies on the map."""
        return 0 <= cell[0] < self.height and 0 <= cell[1] < self.width

    def index(self, cell: Cell) -> int:
        """Flat index of an in-bounds cell."""
        return cell[0] * self.width + cell[1]

    def cell(self, i: int) -> Cell:
        """``(row, col)`` of a flat index."""
        r, c = divmod(i, self.width)
        return (r, c)

    def is_traversable(self, cell: Cell) -> bool:
        """Whether an in-bounds cell may be entered."""
        return self.trav[cell[0] * self.width + cell[1]]

    def diff(self, grid: npt.NDArray[np.generic]) -> list[Cell]:
        """Cells whose traversability or cost differs between this graph and a new map."""
        mask = traversable_mask(grid, self.config.unknown_is_traversable)
        if mask.shape != self.mask.shape:
            raise ValueError(f"map shape changed from {self.mask.shape} to {mask.shape}")
        rows, cols = np.nonzero((mask != self.mask) | (cell_penalties(grid) != self.penalty))
        return list(zip(rows.tolist(), cols.tolist(), strict=True))

    def apply_changes(self, changes: Iterable[tuple[Cell, bool]]) -> set[int]:
        """Set the traversability of cells (costs kept); return the flat cells whose edges
        changed. ``changes`` yields ``((row, col), traversable)``; see :meth:`apply_values`."""
        w = self.width
        return self.apply_values(
            (cell, t, self.pen[cell[0] * w + cell[1]] if self.in_bounds(cell) else 0)
            for cell, t in changes
        )

    def apply_values(self, changes: Iterable[tuple[Cell, bool, int]]) -> set[int]:
        """Set traversability and cost penalty of cells; return the flat cells whose edges
        changed. ``changes`` yields ``((row, col), traversable, penalty)``. Cells that do not
        change are ignored; out-of-map cells raise ``ValueError``."""
        w, h = self.width, self.height
        trav, pen = self.trav, self.pen
        touched: set[int] = set()
        add_block = touched.update
        final: dict[int, tuple[bool, int]] = {}
        for (r, c), value, penalty in changes:
            if not (0 <= r < h and 0 <= c < w):
                raise ValueError(f"cell {(r, c)} is outside the {h}×{w} map")
            i = r * w + c
            if trav[i] == value and pen[i] == penalty:
                continue
            trav[i] = value
            pen[i] = penalty
            final[i] = (value, penalty)
            if 0 < r < h - 1 and 0 < c < w - 1:
                n, s = i - w, i + w
                add_block((n - 1, n, n + 1, i - 1, i, i + 1, s - 1, s, s + 1))
            else:
                for rr in range(max(r - 1, 0), min(r + 2, h)):
                    for cc in range(max(c - 1, 0), min(c + 2, w)):
                        touched.add(rr * w + cc)
        if final:
            self._frame = None  # cells set one by one: the last whole frame no longer says it
            idx = list(final)
            self.mask.reshape(-1)[idx] = [v for v, _ in final.values()]
            self.penalty.reshape(-1)[idx] = [p for _, p in final.values()]
            if self._adj is not None:
                self._rebuild(touched)
        return touched

    def apply_map(self, grid: npt.NDArray[np.generic]) -> tuple[int, npt.NDArray[np.intp]]:
        """Take a whole new planning map (what :meth:`diff` compares against): how many cells
        changed (traversability or penalty), and the flat cells whose edges changed, sorted.

        The same result as :meth:`apply_values` with every changed cell (issue 12), found with
        array operations: the raw values are compared with the last whole frame first, so only
        cells whose value moved are classified (a frame usually moves a few of 40 000), and the
        touched cells are the changed ones' 3 × 3 blocks, clipped to the map."""
        if grid.ndim != 2 or grid.shape != self.mask.shape:
            raise ValueError(f"map shape changed from {self.mask.shape} to {grid.shape}")
        flat = grid.reshape(-1)
        last = self._frame
        if last is not None and last.dtype == grid.dtype:
            candidates = np.flatnonzero(flat != last.reshape(-1))
        else:
            candidates = np.arange(self.size, dtype=np.intp)
        self._frame = grid.copy()
        values = flat[candidates].reshape(1, -1)
        mask = traversable_mask(values, self.config.unknown_is_traversable).reshape(-1)
        penalty = cell_penalties(values).reshape(-1)
        flat_mask, flat_pen = self.mask.reshape(-1), self.penalty.reshape(-1)
        moved = (mask != flat_mask[candidates]) | (penalty != flat_pen[candidates])
        idx = candidates[moved]
        if idx.size == 0:
            return 0, idx
        mask, penalty = mask[moved], penalty[moved]
        flat_mask[idx], flat_pen[idx] = mask, penalty
        trav, pen = self.trav, self.pen
        for i, v, q in zip(idx.tolist(), mask.tolist(), penalty.tolist(), strict=True):
            trav[i] = v
            pen[i] = q
        touched = _blocks(idx, self.height, self.width)
        if self._adj is not None:
            self._rebuild(touched.tolist())
        return int(idx.size), touched

    def path_cost(self, cells: list[Cell]) -> int:
        """Cost of a cell path along graph edges; ``INF`` if a step is not an edge."""
        total = 0
        for a, b in itertools.pairwise(cells):
            j = self.index(b)
            for k, cost in self.adj[self.index(a)]:
                if k == j:
                    total += cost
                    break
            else:
                return INF
        return total
