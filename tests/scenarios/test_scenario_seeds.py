"""Every scenario on several seeds, its controls, and the documented regressions (issue 9).

These are the slow tests of the suite: each scenario runs the whole robot in the simulator
(most with the depth camera rendering at 10 Hz), once per seed and once per control. All the
(scenario, seed) runs the selected tests need go into one process pool (up to the core count)
at the first test, so that both cores work; every test then reads its runs.

A scenario that fails honestly — a limit set from what the behaviour should achieve that the
robot does not meet, or a control that does not fail — is marked ``xfail(strict=True)`` with
the reason, so that it shows here and turns red the day it starts to pass.
"""

from __future__ import annotations

from typing import Any

import pytest

from scenarios.registry import scenario_names
from scenarios.seeds import run_seeds

CI_SEEDS = (0, 1, 2)

#: Scenarios that do not pass on the CI seeds, and why (measured; docs/scenarios.md).
KNOWN_FAILURES: dict[str, str] = {}

#: The documented regressions (docs/architecture.md, issue 9): (scenario, control name prefix).
REGRESSIONS: dict[str, tuple[str, str]] = {
    "no double support": ("walk", "no double support"),
    "stiff servo gains": ("walk", "stiff servo gains"),
    "mode 1 on the stone": ("fsr-stone", "mode 1"),
    "mode 1 on the step": ("fsr-step-down", "mode 1"),
    "no balancing": ("balance", "mode 1 (no balancing)"),
}
#: Regressions whose control does not fail (measured), and why.
KNOWN_PASSING_REGRESSIONS: dict[str, str] = {}


def _param(name: str, known: dict[str, str]) -> Any:
    if name in known:
        return pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=known[name]))
    return name


@pytest.fixture(scope="module")
def runs(request: pytest.FixtureRequest) -> dict[str, list[dict[str, Any]]]:
    wanted: set[str] = set()
    for item in request.session.items:
        spec = getattr(item, "callspec", None)
        if spec is None or getattr(item, "module", None) is not request.module:
            continue
        if "name" in spec.params:
            wanted.add(spec.params["name"])
        if "regression" in spec.params:
            wanted.add(REGRESSIONS[spec.params["regression"]][0])
    return run_seeds(sorted(wanted), CI_SEEDS)


@pytest.mark.parametrize("name", [_param(n, KNOWN_FAILURES) for n in scenario_names()])
def test_scenario_passes_on_every_ci_seed(name: str, runs: dict[str, list[dict[str, Any]]]) -> None:
    assert [r["seed"] for r in runs[name]] == list(CI_SEEDS)
    for run in runs[name]:
        assert run["controls"], f"{name} names no control run"
        assert run["criteria"], f"{name} has no criteria"
    failed = {
        r["seed"]: [f"{c['name']}: {c['detail']}" for c in r["criteria"] if not c["passed"]]
        + [f"control {k['name']!r} passed" for k in r["controls"] if k["passed"]]
        for r in runs[name]
        if not r["passed"]
    }
    assert not failed, failed


@pytest.mark.parametrize("regression", [_param(n, KNOWN_PASSING_REGRESSIONS) for n in REGRESSIONS])
def test_documented_regression_fails_its_scenario(
    regression: str, runs: dict[str, list[dict[str, Any]]]
) -> None:
    """The scenario's criteria, applied to the run with the regression, fail on every seed."""
    name, prefix = REGRESSIONS[regression]
    for run in runs[name]:
        matches = [c for c in run["controls"] if c["name"].startswith(prefix)]
        assert len(matches) == 1, [c["name"] for c in run["controls"]]
        control = matches[0]
        assert not control["passed"], (
            f"seed {run['seed']}: {name} passes with the regression '{regression}': "
            f"{control['metrics']}"
        )
