"""Issue 14's drift comparisons: a scenario run on each seed with scan matching off and on.

``explore`` and ``planning-random`` each print a table of these (``python -m
hexapod.scenarios.explore SEEDS``, ``python -m hexapod.scenarios.planning_random SEEDS``).
The runs go to spawned worker processes, as ``hexapod scenario --seeds`` does.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

from robot_core.config import RobotConfig

Metrics = dict[str, object]
RunWithConfig = Callable[[int, RobotConfig], Metrics]
"""A scenario run: seed and robot configuration → its metrics. Module-level (or a
``functools.partial`` of one): it is sent to a worker process."""


def with_matching(matching: bool, config: RobotConfig | None = None) -> RobotConfig:
    """``config`` (default: the default configuration) with scan matching switched on or off."""
    config = config or RobotConfig()
    return dataclasses.replace(
        config, localisation=dataclasses.replace(config.localisation, matching=matching)
    )


def matching_off_and_on(
    run: RunWithConfig, seeds: Sequence[int], workers: int = 2
) -> dict[tuple[int, bool], Metrics]:
    """``run`` on every seed with matching off, then on; keyed (seed, matching), in that order."""
    jobs = [(seed, matching) for seed in seeds for matching in (False, True)]
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=context) as pool:
        results = pool.map(_run_job, [(run, seed, matching) for seed, matching in jobs])
        return dict(zip(jobs, results, strict=True))


def _run_job(job: tuple[RunWithConfig, int, bool]) -> Metrics:
    run, seed, matching = job
    return run(seed, with_matching(matching))
