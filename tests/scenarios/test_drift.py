"""The drift comparisons' runner (scenarios/drift.py): every seed with scan matching off and
then on, each in a spawned worker, the configuration it ran with handed to the run."""

from __future__ import annotations

import functools
import os

from hexapod.scenarios.drift import matching_off_and_on, with_matching
from robot_core.config import RobotConfig

DEFAULT_MATCHING = RobotConfig().localisation.matching


def _report(seed: int, config: RobotConfig, tag: str) -> dict[str, object]:
    return {
        "seed": seed,
        "matching": config.localisation.matching,
        "tag": tag,
        "pid": os.getpid(),
        "default_otherwise": with_matching(DEFAULT_MATCHING, config) == RobotConfig(),
    }


def test_with_matching_changes_only_the_matching_flag() -> None:
    base = RobotConfig()
    for matching in (False, True):
        changed = with_matching(matching, base)
        assert changed.localisation.matching is matching
        assert with_matching(DEFAULT_MATCHING, changed) == base
    assert with_matching(not DEFAULT_MATCHING) != base  # control: it does change


def test_every_seed_runs_off_then_on_in_worker_processes() -> None:
    runs = matching_off_and_on(functools.partial(_report, tag="x"), (3, 5), workers=2)
    assert list(runs) == [(3, False), (3, True), (5, False), (5, True)]
    for (seed, matching), metrics in runs.items():
        assert metrics["seed"] == seed and metrics["matching"] is matching
        assert metrics["tag"] == "x" and metrics["default_otherwise"] is True
        assert metrics["pid"] != os.getpid()
