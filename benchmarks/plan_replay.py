"""D* Lite on the robot's own change pattern: replay the plan requests of real mode-5 runs.

Records every plan request the navigator made (whole planning map, start, goal — exactly what
``Navigator`` hands its planner, which feeds D* Lite the whole frame through ``update_map``)
while the planning scenarios run (``planning-dynamic``: a box dropped in front of the robot;
``planning-static``: around a box; each for a few seeds), then replays the same requests through

- D* Lite: ``update_map`` (finds the changed cells) + ``plan``, incremental across the run —
  what mode 5 pays per replan; with its compiled hot loop where it was built (what the robot
  runs) and as the pure-Python reference;
- our A* from scratch: ``plan`` per request (its graph rebuilt from the map untimed);
- pyastar2d (C++), if installed: weights from the map + ``astar_path`` per request (its own
  diagonal rule, so not the same paths).

Paired per request: median and p95 of each, and of the per-request ratio D* Lite / pyastar2d.
Each planner is replayed ``repeats`` times and the per-request minimum kept (load spikes from
other processes drop out). ``hexapod bench --only plan-replay``.
"""

from __future__ import annotations

import itertools
import logging
import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from robot_core.navigation import navigator as navigator_module
from robot_core.navigation.path_planner import InlinePlanPort, PlanJob
from robot_core.planning import AStarPlanner, DStarLitePlanner, PlannerConfig
from robot_core.planning.cells import traversable_mask
from robot_core.planning.dstar_lite import COMPILED_AVAILABLE

log = logging.getLogger(__name__)

SCENARIOS = ("planning-dynamic", "planning-static")


class RecordingPlanPort(InlinePlanPort):
    """The navigator's inline planner, keeping every request it was given."""

    recorded: ClassVar[list[PlanJob]] = []

    def submit(self, job: PlanJob) -> int:
        RecordingPlanPort.recorded.append(job)
        return super().submit(job)


@contextmanager
def _recording() -> Iterator[list[PlanJob]]:
    original = navigator_module.InlinePlanPort
    RecordingPlanPort.recorded = []
    navigator_module.InlinePlanPort = RecordingPlanPort  # type: ignore[misc]
    try:
        yield RecordingPlanPort.recorded
    finally:
        navigator_module.InlinePlanPort = original  # type: ignore[misc]


def record(scenario: str, seed: int) -> list[PlanJob]:
    """The plan requests of one scenario run (in order)."""
    from hexapod.scenarios.registry import ScenarioOptions, run_scenario

    with _recording() as jobs:
        run_scenario(scenario, ScenarioOptions(seed=seed))
        return list(jobs)


def _timed(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _replay_dstar(
    run: list[PlanJob], config: PlannerConfig, compiled: bool | None = None
) -> list[float]:
    planner = DStarLitePlanner(config, compiled=compiled)
    times = []
    for i, job in enumerate(run):

        def step(job: PlanJob = job, first: bool = i == 0) -> None:
            if first:
                planner.set_map(job.plan)
            else:
                planner.update_map(job.plan)
            planner.plan(job.start, job.goal)

        times.append(_timed(step))
    return times


def _replay_astar(run: list[PlanJob], config: PlannerConfig) -> list[float]:
    """A*'s search only (its graph is rebuilt from each map untimed, as in benchmarks.planning)."""
    planner = AStarPlanner(config)
    times = []
    for job in run:
        planner.set_map(job.plan)
        assert planner.graph is not None
        planner.graph.adj  # noqa: B018  (the adjacency lists are built on first use: untimed)

        def step(job: PlanJob = job) -> None:
            planner.plan(job.start, job.goal)

        times.append(_timed(step))
    return times


def _pyastar_weights(plan: npt.NDArray[np.uint8], unknown_ok: bool) -> npt.NDArray[np.float32]:
    weights = np.ones(plan.shape, dtype=np.float32)
    weights[~traversable_mask(plan, unknown_ok)] = np.inf
    return weights


def _replay_pyastar(run: list[PlanJob], config: PlannerConfig, pyastar2d: Any) -> list[float]:
    times = []
    for job in run:

        def step(job: PlanJob = job) -> None:
            weights = _pyastar_weights(job.plan, config.unknown_is_traversable)
            pyastar2d.astar_path(weights, job.start, job.goal, allow_diagonal=True)

        times.append(_timed(step))
    return times


def _min_over(passes: list[list[float]]) -> list[float]:
    return [min(v) for v in zip(*passes, strict=True)]


def _summary_ms(values_s: list[float]) -> dict[str, float]:
    ms = sorted(v * 1e3 for v in values_s)
    if not ms:
        return {"n": 0}
    return {
        "n": len(ms),
        "median_ms": round(statistics.median(ms), 3),
        "p95_ms": round(ms[min(len(ms) - 1, round(0.95 * (len(ms) - 1)))], 3),
        "max_ms": round(ms[-1], 3),
    }


def run(quick: bool = False, repeats: int | None = None) -> dict[str, Any]:
    try:
        import pyastar2d
    except ImportError:
        pyastar2d = None
    seeds = (0,) if quick else (0, 1, 2)
    repeats = repeats or (1 if quick else 3)
    config = PlannerConfig()
    runs = [record(name, seed) for name in SCENARIOS for seed in seeds]
    times: dict[str, list[float]] = {"dstar_lite": [], "astar": [], "pyastar2d": []}
    times["dstar_lite_python"] = []
    changed_cells: list[int] = []
    for jobs in runs:
        times["dstar_lite"] += _min_over([_replay_dstar(jobs, config) for _ in range(repeats)])
        times["dstar_lite_python"] += _min_over(
            [_replay_dstar(jobs, config, compiled=False) for _ in range(repeats)]
        )
        times["astar"] += _min_over([_replay_astar(jobs, config) for _ in range(repeats)])
        if pyastar2d is not None:
            passes = [_replay_pyastar(jobs, config, pyastar2d) for _ in range(repeats)]
            times["pyastar2d"] += _min_over(passes)
        changed_cells += [
            int(np.count_nonzero(a.plan != b.plan)) for a, b in itertools.pairwise(jobs)
        ]
    result: dict[str, Any] = {
        "recorded": f"{len(runs)} runs of {', '.join(SCENARIOS)} (seeds {list(seeds)})",
        "requests": len(times["dstar_lite"]),
        "changed_cells_per_request_median": statistics.median(changed_cells)
        if changed_cells
        else 0,
        "dstar_lite_compiled": COMPILED_AVAILABLE,
        "dstar_lite_update_map_plus_plan": _summary_ms(times["dstar_lite"]),
        "dstar_lite_python_update_map_plus_plan": _summary_ms(times["dstar_lite_python"]),
        "astar_search_from_scratch": _summary_ms(times["astar"]),
        "pyastar2d_from_scratch": _summary_ms(times["pyastar2d"])
        if pyastar2d is not None
        else "not installed (pip install pyastar2d)",
    }
    if pyastar2d is not None:
        ratio = [d / p for d, p in zip(times["dstar_lite"], times["pyastar2d"], strict=True)]
        result["dstar_over_pyastar2d_paired_median"] = round(statistics.median(ratio), 3)
        result["dstar_over_pyastar2d_paired_p95"] = round(
            sorted(ratio)[min(len(ratio) - 1, round(0.95 * (len(ratio) - 1)))], 3
        )
    ratio_a = [a / d for d, a in zip(times["dstar_lite"], times["astar"], strict=True)]
    result["astar_over_dstar_paired_median"] = round(statistics.median(ratio_a), 3)
    result["goal"] = "D* Lite p95 ≤ pyastar2d p95 (full replan)"
    return result


def main() -> None:
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    print(json.dumps(run(args.quick), indent=2))


if __name__ == "__main__":
    main()
