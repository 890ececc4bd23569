"""D* Lite (Koenig & Likhachev 2002, the optimized version of their Fig. 4) on the planning map.

The search runs backwards from the goal; ``g``/``rhs`` are costs-to-goal in integer cost units.
Keys ``[min(g, rhs) + h(s_start, s) + k_m; min(g, rhs)]`` are packed into one integer
``k1 · 2**42 + k2`` (lexicographic order preserved, one int compare per heap operation). The
queue is a binary heap of ints ``key << _ubits | s`` (``_ubits`` bits hold the cell, so int order
is ``(key, s)`` order) with lazy deletion: ``_qkey[s]`` is the entry ``s`` is queued under, or
``-1``; heap entries that differ are stale and skipped.

Incremental use (thesis Algorithm 3, lines 24–35): when the robot has moved, ``k_m`` grows by
``h(s_last, s_start)``; map changes mark the cells whose edges changed (a cell and its 8
neighbours) and their ``rhs`` is recomputed from their current successors, then
``ComputeShortestPath`` repairs only what the change made inconsistent. A new goal
re-initialises the search. A new map (``set_map``) does too.

Path extraction walks from the start to the successor minimising ``c(s, s') + g(s')``; ties go
to the successor that keeps the previous step's direction (fewer zig-zags). It is capped at
``max_path_cells`` and refuses to revisit a cell, so it cannot oscillate between two cells; a
failure there is reported as ``NoPath(EXTRACTION_FAILED)`` rather than looping.

Incremental extraction (same result, less work): the walk is deterministic in the state
``(cell, previous step)``, and the choice at a cell depends only on its edges and the ``g`` of its
neighbours. So after a replan the walk from the new start stops as soon as it joins the previous
path at a state that path also had, beyond the last previous-path cell whose choice may have
changed (its edges changed, or a neighbour's ``g`` was changed by this replan's expansions); the
rest is the previous path's tail. A join that would revisit a cell of the new prefix or exceed
``max_path_cells`` is not taken, so failures are reported exactly as a full walk reports them.
``_extract`` is the full walk and the reference for the tests.

Compiled hot loop: where ``pip install`` could build ``robot_core/planning/_dstar_core.c`` (a C
extension, optional in setup.py), the planner runs the same search and a full greedy walk in
C (``compiled=True``, the default then; :data:`COMPILED_AVAILABLE` says whether it was built).
This module's Python search is the reference and the fallback: both give the same paths,
costs and expansion counts on the same inputs (tests/planning/test_dstar_compiled.py).
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

from robot_core.planning.base import GraphPlannerBase
from robot_core.planning.grid import DIAGONAL_COST, INF, ORTHOGONAL_COST, Cell, PlannerConfig
from robot_core.planning.types import NoPath, NoPathReason, PathFound, PlanResult

try:
    from robot_core.planning import _dstar_core  # type: ignore[attr-defined]
except ImportError:  # not built (no compiler at install time): the pure-Python search
    _dstar_core = None

COMPILED_AVAILABLE: bool = _dstar_core is not None
"""Whether the C hot loop was built and imports (else every planner runs pure Python)."""


class _Engine(Protocol):
    """The C engine's interface (robot_core/planning/_dstar_core.c); cells are flat indices."""

    km: int

    def set_trav(self, mask: object, /) -> None: ...
    def set_pen(self, penalties: object, /) -> None: ...
    def initialise(self, s: int, t: int, /) -> None: ...
    def move_start(self, last: int, s: int, /) -> None: ...
    def apply_pending(self, cells: Iterable[int], s: int, /) -> None: ...
    def compute(self, s: int, /) -> int: ...
    def extract(self, s: int, t: int, cap: int, /) -> tuple[int, list[Cell], int, int]: ...
    def g(self, i: int, /) -> int: ...
    def rhs(self, i: int, /) -> int: ...


_SHIFT = 42
_EXTRACT_OK, _EXTRACT_TOO_LONG, _EXTRACT_STUCK = 0, 1, 2
_DIAG_EXTRA = DIAGONAL_COST - ORTHOGONAL_COST


@dataclass(frozen=True)
class _Path:
    """The last extracted path: flat cells, ``(row, col)`` cells, cumulative costs, positions."""

    idx: list[int]
    cells: tuple[Cell, ...]
    cum: list[int]
    pos: dict[int, int]

    @classmethod
    def build(cls, idx: list[int], cells: tuple[Cell, ...], cum: list[int]) -> _Path:
        return cls(idx, cells, cum, dict(zip(idx, range(len(idx)), strict=True)))


class DStarLitePlanner(GraphPlannerBase):
    """Incremental D* Lite planner; call :meth:`plan` again after every move or map change."""

    def __init__(
        self, config: PlannerConfig | None = None, *, compiled: bool | None = None
    ) -> None:
        """``compiled``: run the C hot loop (``None``: when it was built; ``True`` where it was
        not raises ``RuntimeError``; ``False``: the pure-Python reference)."""
        super().__init__(config)
        if compiled and not COMPILED_AVAILABLE:
            raise RuntimeError(
                "the compiled D* Lite (robot_core.planning._dstar_core) was not built: "
                "reinstall with a C compiler and Python headers, or pass compiled=False"
            )
        self.compiled = COMPILED_AVAILABLE if compiled is None else compiled
        self._engine: _Engine | None = None
        self._trav_stale = True
        self._initialised = False
        self._goal = -1
        self._s_last = -1
        self._km = 0
        self._g: list[int] = []
        self._rhs: list[int] = []
        self._qkey: list[int] = []
        self._heap: list[int] = []
        self._ubits = 1
        self._pending: set[int] = set()
        self._path: _Path | None = None

    # -- hooks from GraphPlannerBase -------------------------------------------------------

    def _map_replaced(self) -> None:
        self._initialised = False
        self._pending.clear()
        self._path = None
        self._engine = None
        self._trav_stale = True

    def _edges_changed(self, touched: set[int]) -> None:
        self._trav_stale = True
        if self._initialised:
            self._pending |= touched

    # -- public -----------------------------------------------------------------------------

    @property
    def km(self) -> int:
        """The key modifier ``k_m`` (cost units); grows as the start moves."""
        if self.compiled:
            return self._engine.km if self._engine is not None else 0
        return self._km

    def plan(self, start: Cell, goal: Cell) -> PlanResult:
        """Shortest path from ``start`` to ``goal``, reusing the previous search when possible."""
        refusal = self._refuse(start, goal)
        self.stats.plans += 1
        self.stats.last_expansions = 0
        if refusal is not None:
            return refusal
        graph = self._require_graph()
        s = graph.index(start)
        t = graph.index(goal)
        if self.compiled:
            return self._plan_compiled(s, t, start, goal)
        if not self._initialised or t != self._goal:
            self._initialise(s, t)
        elif s != self._s_last:
            self._km += self._h(self._s_last, s)
            self._s_last = s
        touched = self._apply_pending(s) if self._pending else ()
        expanded: list[int] = []
        self._compute_shortest_path(s, expanded)
        expansions = len(expanded)
        self.stats.last_expansions = expansions
        self.stats.expansions += expansions
        previous, self._path = self._path, None
        if self._rhs[s] >= INF and self._g[s] >= INF:
            return NoPath(NoPathReason.UNREACHABLE, f"no path from {start} to {goal}")
        last_dirty = -1
        if previous is not None:
            last_dirty = self._last_dirty(previous, touched, expanded)
        result, self._path = self._walk(s, t, previous, last_dirty, fast=True)
        return result

    # -- internals --------------------------------------------------------------------------

    def _plan_compiled(self, s: int, t: int, start: Cell, goal: Cell) -> PlanResult:
        """:meth:`plan` with the search and the walk in C (same steps as the Python ones)."""
        assert _dstar_core is not None
        graph = self._require_graph()
        engine = self._engine
        if engine is None:
            engine = self._engine = _dstar_core.Engine(
                graph.height, graph.width, self.config.cost_weight
            )
            assert engine is not None
        if self._trav_stale:
            engine.set_trav(graph.mask)
            engine.set_pen(graph.penalty)
            self._trav_stale = False
        if not self._initialised or t != self._goal:
            engine.initialise(s, t)
            self._goal, self._s_last = t, s
            self._pending.clear()
            self._initialised = True
            self.stats.reinitialisations += 1
        elif s != self._s_last:
            engine.move_start(self._s_last, s)
            self._s_last = s
        if self._pending:
            engine.apply_pending(self._pending, s)
            self._pending = set()
        expansions = int(engine.compute(s))
        self.stats.last_expansions = expansions
        self.stats.expansions += expansions
        if engine.rhs(s) >= INF and engine.g(s) >= INF:
            return NoPath(NoPathReason.UNREACHABLE, f"no path from {start} to {goal}")
        cap = self.config.max_path_cells or graph.size
        status, cells, cost, stuck_at = engine.extract(s, t, cap)
        if status == _EXTRACT_TOO_LONG:
            return NoPath(NoPathReason.EXTRACTION_FAILED, f"path longer than {cap} cells")
        if status == _EXTRACT_STUCK:
            return NoPath(
                NoPathReason.EXTRACTION_FAILED,
                f"path extraction stuck at {graph.cell(stuck_at)} (inconsistent search state)",
            )
        return PathFound(tuple(cells), int(cost))

    def _h(self, a: int, b: int) -> int:
        w = self._require_graph().width
        ar, ac = divmod(a, w)
        br, bc = divmod(b, w)
        dr = ar - br if ar > br else br - ar
        dc = ac - bc if ac > bc else bc - ac
        if dr > dc:
            return ORTHOGONAL_COST * dr + _DIAG_EXTRA * dc
        return ORTHOGONAL_COST * dc + _DIAG_EXTRA * dr

    def _entry(self, u: int, s: int) -> int:
        """The heap entry of ``u``: its packed key shifted left by ``_ubits``, plus ``u``."""
        m = min(self._g[u], self._rhs[u])
        key = ((m + self._h(s, u) + self._km) << _SHIFT) + m
        return (key << self._ubits) | u

    def _initialise(self, s: int, t: int) -> None:
        n = self._require_graph().size
        self._ubits = max(n.bit_length(), 1)
        self._g = [INF] * n
        self._rhs = [INF] * n
        self._qkey = [-1] * n
        self._km = 0
        self._goal = t
        self._s_last = s
        self._rhs[t] = 0
        entry = self._entry(t, s)
        self._qkey[t] = entry
        self._heap = [entry]
        self._pending.clear()
        self._path = None
        self._initialised = True
        self.stats.reinitialisations += 1

    def _apply_pending(self, s: int) -> set[int]:
        """Recompute ``rhs`` of the cells whose edges changed and requeue them; return them."""
        graph = self._require_graph()
        adj, w = graph.adj, graph.width
        g, rhs, qkey, heap, goal = self._g, self._rhs, self._qkey, self._heap, self._goal
        km, ub, shift, diag_extra = self._km, self._ubits, _SHIFT, _DIAG_EXTRA
        sr, sc = divmod(s, w)
        heappush = heapq.heappush
        pending, self._pending = self._pending, set()
        for u in pending:
            if u != goal:
                best = INF
                for v, c in adj[u]:
                    gv = g[v]
                    if gv < INF and c + gv < best:
                        best = c + gv
                rhs[u] = best
            gu, ru = g[u], rhs[u]
            if gu != ru:  # UpdateVertex(u)
                m = gu if gu < ru else ru
                r, c = divmod(u, w)
                dr = r - sr if r > sr else sr - r
                dc = c - sc if c > sc else sc - c
                hh = 1000 * dr + diag_extra * dc if dr > dc else 1000 * dc + diag_extra * dr
                entry = ((((m + hh + km) << shift) + m) << ub) | u
                if qkey[u] != entry:
                    qkey[u] = entry
                    heappush(heap, entry)
            else:
                qkey[u] = -1
        return pending

    def _compute_shortest_path(self, s: int, expanded: list[int]) -> None:
        """ComputeShortestPath; appends every vertex it expands (its ``g`` changed).

        Heap entries are ``key << _ubits | u`` (one int compare, same order as ``(key, u)``);
        ``qkey[u]`` is the entry ``u`` is queued under, or -1.
        """
        graph = self._require_graph()
        adj = graph.adj
        w = graph.width
        g, rhs, qkey, heap, goal = self._g, self._rhs, self._qkey, self._heap, self._goal
        km, ub = self._km, self._ubits
        umask = (1 << ub) - 1
        sr, sc = divmod(s, w)
        heappush, heappop, heapreplace = heapq.heappush, heapq.heappop, heapq.heapreplace
        shift = _SHIFT
        diag_extra = _DIAG_EXTRA
        record = expanded.append

        def update(u: int) -> None:
            gu, ru = g[u], rhs[u]
            if gu != ru:
                m = gu if gu < ru else ru
                r, c = divmod(u, w)
                dr = r - sr if r > sr else sr - r
                dc = c - sc if c > sc else sc - c
                hh = 1000 * dr + diag_extra * dc if dr > dc else 1000 * dc + diag_extra * dr
                entry = ((((m + hh + km) << shift) + m) << ub) | u
                if qkey[u] != entry:
                    qkey[u] = entry
                    heappush(heap, entry)
            else:
                qkey[u] = -1

        # k_start (as an entry bound: top_key < k_start <=> top < k_start << ub, the low ub bits
        # hold u) changes only when g(s) or rhs(s) do, i.e. after an expansion.
        gs, rs = g[s], rhs[s]
        ms = gs if gs < rs else rs
        start_bound = (((ms + km) << shift) + ms) << ub
        while heap:
            top = heap[0]
            u = top & umask
            if qkey[u] != top:
                heappop(heap)
                continue
            if not (top < start_bound or rs > gs):
                break
            gu, ru = g[u], rhs[u]
            m = gu if gu < ru else ru
            r, c = divmod(u, w)
            dr = r - sr if r > sr else sr - r
            dc = c - sc if c > sc else sc - c
            hh = 1000 * dr + diag_extra * dc if dr > dc else 1000 * dc + diag_extra * dr
            fresh = ((((m + hh + km) << shift) + m) << ub) | u
            if top < fresh:  # key grew since it was queued (k_m): requeue
                qkey[u] = fresh
                heapreplace(heap, fresh)
                continue
            heappop(heap)
            qkey[u] = -1
            record(u)
            if gu > ru:
                g[u] = ru
                for v, c in adj[u]:
                    if v != goal and c + ru < rhs[v]:
                        rv = rhs[v] = c + ru
                        # update(v), inlined (the hot path): g(v) > rv here unless equal
                        gv = g[v]
                        if gv != rv:
                            m = gv if gv < rv else rv
                            vr, vc = divmod(v, w)
                            dr = vr - sr if vr > sr else sr - vr
                            dc = vc - sc if vc > sc else sc - vc
                            if dr > dc:
                                hh = 1000 * dr + diag_extra * dc
                            else:
                                hh = 1000 * dc + diag_extra * dr
                            entry = ((((m + hh + km) << shift) + m) << ub) | v
                            if qkey[v] != entry:
                                qkey[v] = entry
                                heappush(heap, entry)
                        else:
                            qkey[v] = -1
            else:
                g[u] = INF
                for v, c in adj[u]:
                    if v != goal and rhs[v] == c + gu:
                        best = INF
                        for x, cx in adj[v]:
                            gx = g[x]
                            if gx < INF and cx + gx < best:
                                best = cx + gx
                        rhs[v] = best
                        update(v)
                update(u)
            gs, rs = g[s], rhs[s]
            ms = gs if gs < rs else rs
            start_bound = (((ms + km) << shift) + ms) << ub

    def _last_dirty(
        self, previous: _Path, touched: set[int] | tuple[()], expanded: list[int]
    ) -> int:
        """Last position on ``previous`` whose extraction choice may differ now (-1: none).

        The choice at ``x`` depends on ``adj[x]`` and ``g`` of ``adj[x]``: it may change if ``x``'s
        edges changed (``touched``) or a neighbour's ``g`` changed (an expanded ``u``; by symmetry
        ``x`` is then in ``adj[u]``, unless ``x``'s edges changed, which ``touched`` covers).
        """
        pos_get = previous.pos.get
        last = -1
        for u in touched:
            p = pos_get(u, -1)
            if p > last:
                last = p
        adj = self._require_graph().adj
        for u in expanded:
            for v, _ in adj[u]:
                p = pos_get(v, -1)
                if p > last:
                    last = p
        return last

    def _extract(self, s: int, t: int) -> PlanResult:
        """Full path extraction from ``s`` (the reference for the incremental one)."""
        return self._walk(s, t, None, -1)[0]

    def _walk(
        self, s: int, t: int, previous: _Path | None, last_dirty: int, fast: bool = False
    ) -> tuple[PlanResult, _Path | None]:
        """Greedy walk from ``s`` to ``t``; joins ``previous`` beyond ``last_dirty`` if it can.

        ``fast`` uses the ``rhs`` invariant to skip the successor scan when going straight on
        wins; the full reference walk (``_extract``) does not, so it works on any ``g``.
        """
        graph = self._require_graph()
        adj, g, w = graph.adj, self._g, graph.width
        cap = self.config.max_path_cells or graph.size
        if previous is not None and last_dirty < 0 and previous.idx[0] == s:
            return PathFound(previous.cells, previous.cum[-1]), previous
        rhs = self._rhs if fast else None
        pos_get = previous.pos.get if previous is not None else None
        path = [s]
        cum = [0]
        seen = {s}
        cost = 0
        u = s
        prev_step = 0
        best_c = 0
        while u != t:
            if len(path) >= cap:
                return NoPath(NoPathReason.EXTRACTION_FAILED, f"path longer than {cap} cells"), None
            want = u + prev_step
            # Fast path: the straight-on successor wins iff it attains the minimum, which is
            # rhs(u) (D* Lite keeps rhs(u) = min over successors of c + g for every u != goal).
            if (
                rhs is not None
                and prev_step
                and (want, best_c) in adj[u]
                and best_c + g[want] == rhs[u] < INF
            ):
                best_v = want
            else:
                best = INF  # c + g(v) >= INF for every v with g(v) = INF, so those never win
                best_v = -1
                best_c = 0
                for v, c in adj[u]:
                    total = c + g[v]
                    if total < best:
                        best, best_v, best_c = total, v, c
                    elif total == best and v == want:
                        best_v, best_c = v, c
            if best_v < 0 or best_v in seen:
                return NoPath(
                    NoPathReason.EXTRACTION_FAILED,
                    f"path extraction stuck at {graph.cell(u)} (inconsistent search state)",
                ), None
            prev_step = best_v - u
            cost += best_c
            u = best_v
            path.append(u)
            cum.append(cost)
            seen.add(u)
            if pos_get is not None:
                j = pos_get(u, -1)
                if j > last_dirty and j > 0 and previous.idx[j - 1] == path[-2]:  # type: ignore[union-attr]
                    joined = self._join(path, seen, cum, previous, j, cap)  # type: ignore[arg-type]
                    if joined is not None:
                        return PathFound(joined.cells, joined.cum[-1]), joined
                    pos_get = None  # a full walk from here gives the same (failing) result
        cells = tuple([divmod(i, w) for i in path])
        return PathFound(cells, cost), _Path.build(path, cells, cum)

    def _join(
        self,
        prefix: list[int],
        seen: set[int],
        cum: list[int],
        previous: _Path,
        j: int,
        cap: int,
    ) -> _Path | None:
        """``prefix`` (ending at ``previous.idx[j]``) + the tail of ``previous``, or ``None``.

        ``None`` when the full walk would fail on the tail: it revisits a prefix cell, or the
        path would reach ``cap`` cells before the goal.
        """
        tail = len(previous.idx) - 1 - j
        if tail and len(prefix) + tail - 1 >= cap:
            return None
        tail_idx = previous.idx[j + 1 :]
        if not seen.isdisjoint(tail_idx):  # seen = set(prefix); prefix[-1] is not in the tail
            return None
        w = self._require_graph().width
        offset = cum[-1] - previous.cum[j]
        idx = prefix + tail_idx
        head: tuple[Cell, ...] = tuple([divmod(i, w) for i in prefix])
        cells = head + previous.cells[j + 1 :]
        costs = cum + [c + offset for c in previous.cum[j + 1 :]]
        return _Path.build(idx, cells, costs)
