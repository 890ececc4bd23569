"""Every thesis experiment scenario passes on the real PyBullet physics (issues 4–6).

These are the slow tests of the suite (each runs the whole robot in the simulator, most with
the depth camera rendering at 10 Hz), so each runs once, with its criteria as the assertions.
"""

from __future__ import annotations

import pytest

from scenarios.registry import ScenarioOptions, run_scenario

SCENARIOS = [
    "mapping",
    "planning-open",
    "planning-static",
    "planning-dynamic",
    "planning-unreachable",
    "fsr-stone",
    "fsr-step-down",
    "fsr-table-edge",
    "obstacle-stop",
    "balance",
]


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_passes(name: str) -> None:
    result = run_scenario(name, ScenarioOptions(seed=0))
    failed = [f"{c.name}: {c.detail}" for c in result.criteria if not c.passed]
    assert result.passed, failed
    assert result.criteria, "a scenario without criteria cannot fail"
