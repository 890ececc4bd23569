"""Benchmark: D* Lite incremental replanning vs A* from scratch vs networkx / pyastar2d.

Scenario (the thesis's planning test 3, repeated): a 200 × 200 planning map (0.1 m cells) with
random obstacle blobs; the robot walks from one corner towards the other along the D* Lite
path, 3 cells per step, and at every step the map changes locally. Every planner sees the same
maps, starts and goal.

"Local changes" (the issue's target, "≥ 10× faster than A* from scratch on local changes") means
changes near the robot's path within a bounded radius: at each step either a lethal disc of
radius 1–3 cells appears centred on the current path 8–25 cells ahead of the robot, or a disc
added earlier disappears (30 %). So every changed cell is within 3 cells of the path and within
28 cells of the robot; cells within 2 cells of the robot and the goal never change.

Timed: D* Lite ``update_cells`` + ``plan`` (the whole incremental replan, graph update
included); A* ``plan`` from scratch (same graph, heuristic and tie-breaking, a binary heap; its
graph update is not timed); networkx ``astar_path`` on an equivalent graph (graph edits not
timed); pyastar2d ``astar_path`` if installed (C++, its own diagonal and corner rules, so not the
same paths). ``shorten_path`` is timed on every replanned D* path. The scenario is recorded
once; each of these is then timed in its own pass over it, repeated (``run``'s ``repeats``) with
the per-sample minimum kept, so the planners do not pollute each other's caches and load spikes
from other processes drop out.

Reported: median / p95 ms and expansions per planner; A* / D* Lite as the ratio of the medians
*and* as the median of the per-replan ratios (paired; the more honest number when the two time
distributions are skewed differently); shortening median / p95 ms and the path lengths it saw.

Run ``python -m hexapod.benchmarks.planning`` (``--quick`` for a short run); ``run(quick)``
returns the numbers as a dict for ``hexapod bench``.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np
import numpy.typing as npt

from robot_core.planning import (
    DIAGONAL_COST,
    FREE,
    LETHAL,
    ORTHOGONAL_COST,
    AStarPlanner,
    Cell,
    DStarLitePlanner,
    PathFound,
    octile,
    shorten_path,
)

try:
    import networkx as nx
except ModuleNotFoundError:  # a test-only peer: without it its comparison says so and is skipped
    nx = None
NETWORKX_SKIPPED = "skipped: needs networkx (pip install networkx)"

logger = logging.getLogger(__name__)

SIZE = 200


def _disc(center: Cell, radius: int, size: int) -> list[Cell]:
    r0, c0 = center
    out = []
    for r in range(max(r0 - radius, 0), min(r0 + radius + 1, size)):
        for c in range(max(c0 - radius, 0), min(c0 + radius + 1, size)):
            if (r - r0) ** 2 + (c - c0) ** 2 <= radius * radius:
                out.append((r, c))
    return out


def make_map(rng: np.random.Generator, size: int = SIZE, blobs: int = 60) -> npt.NDArray[np.uint8]:
    """A planning map with random lethal discs of radius 2–7 cells."""
    grid = np.full((size, size), FREE, dtype=np.uint8)
    for _ in range(blobs):
        center = (int(rng.integers(size)), int(rng.integers(size)))
        for r, c in _disc(center, int(rng.integers(2, 8)), size):
            grid[r, c] = LETHAL
    return grid


def _nx_graph(grid: npt.NDArray[np.uint8]) -> nx.Graph:
    h, w = grid.shape
    free = grid < LETHAL
    graph = nx.Graph()
    for r in range(h):
        for c in range(w):
            if free[r, c]:
                graph.add_node((r, c))
    for r in range(h):
        for c in range(w):
            _nx_add_edges(graph, free, r, c)
    return graph


def _nx_add_edges(graph: nx.Graph, free: npt.NDArray[np.bool_], r: int, c: int) -> None:
    h, w = free.shape
    if not free[r, c]:
        return
    for dr, dc in ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)):
        rr, cc = r + dr, c + dc
        if not (0 <= rr < h and 0 <= cc < w) or not free[rr, cc]:
            continue
        if dr and dc and not (free[rr, c] and free[r, cc]):
            continue
        graph.add_edge((r, c), (rr, cc), weight=DIAGONAL_COST if dr and dc else ORTHOGONAL_COST)


def _nx_apply(graph: nx.Graph, grid: npt.NDArray[np.uint8], cells: list[Cell]) -> None:
    """Make the networkx graph match ``grid`` around the changed cells."""
    h, w = grid.shape
    free = grid < LETHAL
    region = {
        (rr, cc)
        for r, c in cells
        for rr in range(max(r - 1, 0), min(r + 2, h))
        for cc in range(max(c - 1, 0), min(c + 2, w))
    }
    for node in region:
        if graph.has_node(node):
            graph.remove_node(node)
    for r, c in region:
        if free[r, c]:
            graph.add_node((r, c))
    for r, c in region:
        _nx_add_edges(graph, free, r, c)


def _replan(
    planner: AStarPlanner | DStarLitePlanner,
    changes: list[tuple[Cell, int]],
    start: Cell,
    goal: Cell,
) -> Any:
    planner.update_cells(changes)
    return planner.plan(start, goal)


def _nx_h(a: Cell, b: Cell) -> int:
    return octile(a[0], a[1], b[0], b[1])


def _timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, (time.perf_counter() - t0) * 1000.0


def _summary(values: list[float]) -> dict[str, float]:
    if not values:
        return {"median": float("nan"), "p95": float("nan"), "n": 0}
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, round(0.95 * (len(ordered) - 1)))]
    return {"median": statistics.median(ordered), "p95": p95, "n": len(ordered)}


@dataclass
class _Episode:
    """One recorded walk: the initial map, then per step the changed cells and the new start."""

    grid: npt.NDArray[np.uint8]
    start: Cell
    goal: Cell
    steps: list[tuple[list[tuple[Cell, int]], Cell]]


def _record(rng: np.random.Generator, episodes: int, steps_per_episode: int) -> list[_Episode]:
    """The scenario: the robot follows its D* Lite path while blobs appear on it ahead."""
    out = []
    for _ in range(episodes):
        grid = make_map(rng)
        start: Cell = (5, 5)
        goal: Cell = (SIZE - 6, SIZE - 6)
        for cell in _disc(start, 4, SIZE) + _disc(goal, 4, SIZE):
            grid[cell] = FREE
        episode = _Episode(grid.copy(), start, goal, [])
        dstar = DStarLitePlanner()
        dstar.set_map(grid)
        result = dstar.plan(start, goal)
        blobs: list[list[Cell]] = []
        for _step in range(steps_per_episode):
            if not isinstance(result, PathFound) or len(result.cells) < 25:
                break
            start = result.cells[3]
            ahead = result.cells[int(rng.integers(8, min(25, len(result.cells) - 1)))]
            if blobs and rng.random() < 0.3:
                cells = blobs.pop(int(rng.integers(len(blobs))))
                value: int = FREE
            else:
                cells = [
                    c
                    for c in _disc(ahead, int(rng.integers(1, 4)), SIZE)
                    if octile(*c, *start) > 2000 and c != goal
                ]
                value = LETHAL
                blobs.append(cells)
            changes = [(cell, value) for cell in cells]
            episode.steps.append((changes, start))
            result = _replan(dstar, changes, start, goal)
        out.append(episode)
    return out


def _pass_grid_planner(
    episodes: list[_Episode], make: Callable[[], AStarPlanner | DStarLitePlanner], incremental: bool
) -> dict[str, list[Any]]:
    """Replay the scenario on one planner; time ``update_cells + plan`` (incremental) or
    ``plan`` alone (from scratch). Keeps each path and the mask it was planned on."""
    out: dict[str, list[Any]] = {"ms": [], "exp": [], "cost": [], "initial": [], "paths": []}
    for ep in episodes:
        planner = make()
        planner.set_map(ep.grid)
        _, ms = _timed(partial(planner.plan, ep.start, ep.goal))
        out["initial"].append(ms)
        assert planner.graph is not None
        for changes, start in ep.steps:
            if incremental:
                result, ms = _timed(partial(_replan, planner, changes, start, ep.goal))
            else:
                planner.update_cells(changes)
                result, ms = _timed(partial(planner.plan, start, ep.goal))
            out["ms"].append(ms)
            out["exp"].append(planner.stats.last_expansions)
            out["cost"].append(getattr(result, "cost", None))
            if incremental and isinstance(result, PathFound):
                out["paths"].append((result.cells, planner.graph.mask.copy()))
    return out


def _pass_shorten(paths: list[tuple[tuple[Cell, ...], npt.NDArray[np.bool_]]]) -> list[float]:
    return [_timed(partial(shorten_path, cells, mask))[1] for cells, mask in paths]


def _pass_networkx(episodes: list[_Episode]) -> list[float]:
    out = []
    for ep in episodes:
        grid = ep.grid.copy()
        graph = _nx_graph(grid)
        for changes, start in ep.steps:
            cells = [c for c, _ in changes]
            for cell, value in changes:
                grid[cell] = value
            _nx_apply(graph, grid, cells)
            try:
                _, ms = _timed(
                    partial(nx.astar_path, graph, start, ep.goal, heuristic=_nx_h, weight="weight")
                )
                out.append(ms)
            except nx.NetworkXNoPath:
                pass
    return out


def _pass_pyastar2d(episodes: list[_Episode], pyastar2d: Any) -> list[float]:
    out = []
    for ep in episodes:
        grid = ep.grid.copy()
        for changes, start in ep.steps:
            for cell, value in changes:
                grid[cell] = value
            weights = np.where(grid < LETHAL, 1.0, np.inf).astype(np.float32)
            _, ms = _timed(
                partial(pyastar2d.astar_path, weights, start, ep.goal, allow_diagonal=True)
            )
            out.append(ms)
    return out


def _min_over_passes(passes: list[list[float]]) -> list[float]:
    return [min(values) for values in zip(*passes, strict=True)]


def run(quick: bool = False, seed: int = 1, repeats: int | None = None) -> dict[str, Any]:
    """Run the benchmark; return per-planner median/p95 ms and expansions, and the ratios.

    The scenario is recorded first; then each planner is timed in its own pass over it (so one
    planner's memory traffic does not evict another's data between replans), and
    ``shorten_path`` in a pass of its own over D* Lite's paths. D* Lite, A*, shortening and
    pyastar2d passes are repeated ``repeats`` times (default 2 quick, 3 full) and each sample is
    the minimum over the passes (load spikes from other processes drop out; the work is
    identical in every pass); networkx runs once. "Replan + shortening" adds the two per replan.
    """
    try:
        import pyastar2d
    except ImportError:  # pragma: no cover - optional
        pyastar2d = None
    rng = np.random.default_rng(seed)
    episodes = _record(rng, 2 if quick else 6, 15 if quick else 40)
    repeats = repeats if repeats is not None else (2 if quick else 3)
    d_passes = [_pass_grid_planner(episodes, DStarLitePlanner, True) for _ in range(repeats)]
    a_passes = [_pass_grid_planner(episodes, AStarPlanner, False) for _ in range(repeats)]
    times: dict[str, list[float]] = {
        "dstar_lite": _min_over_passes([p["ms"] for p in d_passes]),
        "astar": _min_over_passes([p["ms"] for p in a_passes]),
        "networkx": _pass_networkx(episodes) if nx is not None else [],
        "pyastar2d": [],
    }
    if pyastar2d is not None:
        times["pyastar2d"] = _min_over_passes(
            [_pass_pyastar2d(episodes, pyastar2d) for _ in range(repeats)]
        )
    d0, a0 = d_passes[0], a_passes[0]
    expansions: dict[str, list[float]] = {"dstar_lite": d0["exp"], "astar": a0["exp"]}
    mismatches = sum(1 for x, y in zip(d0["cost"], a0["cost"], strict=True) if x != y)
    shorten_ms = _min_over_passes([_pass_shorten(d0["paths"]) for _ in range(repeats)])
    shorten_cells = [float(len(cells)) for cells, _ in d0["paths"]]
    found = [cost is not None for cost in d0["cost"]]
    replanned = [d for d, ok in zip(times["dstar_lite"], found, strict=True) if ok]
    replan_and_shorten_ms = [d + sh for d, sh in zip(replanned, shorten_ms, strict=True)]
    initial_ms = _min_over_passes([p["initial"] for p in d_passes])
    summary: dict[str, Any] = {
        "map": f"{SIZE}x{SIZE}",
        "replans": len(times["dstar_lite"]),
        "repeats": repeats,
        "cost_mismatches_dstar_vs_astar": mismatches,
        "dstar_initial_plan_ms": _summary(initial_ms),
        "any_angle_shorten_ms": _summary(shorten_ms),
        "any_angle_shorten_path_cells": _summary(shorten_cells),
        "dstar_replan_plus_shorten_ms": _summary(replan_and_shorten_ms),
        "ms": {k: _summary(v) for k, v in times.items() if v},
        "expansions": {k: _summary(v) for k, v in expansions.items()},
    }
    if nx is None:
        summary["networkx"] = NETWORKX_SKIPPED
    d_ms = summary["ms"]["dstar_lite"]["median"]
    d_exp = summary["expansions"]["dstar_lite"]["median"]
    summary["ratios_vs_dstar_lite"] = {
        k: {"median_ms": v["median"] / d_ms} for k, v in summary["ms"].items() if k != "dstar_lite"
    }
    paired = [a / max(d, 1e-6) for a, d in zip(times["astar"], times["dstar_lite"], strict=True)]
    summary["ratios_vs_dstar_lite"]["astar"]["median_of_paired_ms"] = statistics.median(paired)
    a_exp = summary["expansions"]["astar"]["median"]
    summary["ratios_vs_dstar_lite"]["astar"]["median_expansions"] = a_exp / max(d_exp, 1.0)
    summary["targets"] = {
        "dstar_median_ms_le_5": d_ms <= 5.0,
        "astar_over_dstar_ge_10": summary["ratios_vs_dstar_lite"]["astar"]["median_ms"] >= 10.0,
        "astar_over_dstar_paired_ge_10": statistics.median(paired) >= 10.0,
        "shorten_median_ms_le_3": summary["any_angle_shorten_ms"]["median"] <= 3.0,
    }
    return summary


def format_table(summary: dict[str, Any]) -> str:
    """The benchmark result as a plain-text table."""
    short = summary["any_angle_shorten_ms"]
    cells = summary["any_angle_shorten_path_cells"]
    both = summary["dstar_replan_plus_shorten_ms"]
    lines = [
        f"planning benchmark, {summary['map']} map, {summary['replans']} local-change replans "
        f"(D* Lite vs A* cost mismatches: {summary['cost_mismatches_dstar_vs_astar']})",
        f"D* Lite initial full plan: median {summary['dstar_initial_plan_ms']['median']:.1f} ms",
        f"any-angle shortening of the replanned paths ({cells['median']:.0f} cells median, "
        f"p95 {cells['p95']:.0f}): median {short['median']:.2f} ms, p95 {short['p95']:.2f} ms; "
        f"D* Lite replan + shortening: median {both['median']:.2f} ms, p95 {both['p95']:.2f} ms",
        f"{'planner':<26}{'median ms':>10}{'p95 ms':>10}{'med exp':>10}{'p95 exp':>10}{'x D*':>8}",
    ]
    labels = {
        "dstar_lite": "D* Lite (update + replan)",
        "astar": "A* from scratch (ours)",
        "networkx": "networkx astar_path",
        "pyastar2d": "pyastar2d (C++)",
    }
    for key, stats in summary["ms"].items():
        exp = summary["expansions"].get(key)
        exp_cols = (
            f"{exp['median']:>10.0f}{exp['p95']:>10.0f}" if exp else f"{'n/a':>10}{'n/a':>10}"
        )
        ratio = summary["ratios_vs_dstar_lite"].get(key, {}).get("median_ms", 1.0)
        lines.append(
            f"{labels[key]:<26}{stats['median']:>10.2f}{stats['p95']:>10.2f}{exp_cols}{ratio:>8.1f}"
        )
    astar_ratios = summary["ratios_vs_dstar_lite"]["astar"]
    lines.append(
        f"A* / D* Lite: ratio of medians {astar_ratios['median_ms']:.1f}×, median of per-replan "
        f"ratios {astar_ratios['median_of_paired_ms']:.1f}×, expansions "
        f"{astar_ratios['median_expansions']:.0f}×"
    )
    lines.append(f"targets: {summary['targets']}")
    return "\n".join(lines)


def main() -> None:
    """Command-line entry: print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="fewer episodes and steps")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    print(format_table(run(quick=args.quick, seed=args.seed)))


if __name__ == "__main__":
    main()
