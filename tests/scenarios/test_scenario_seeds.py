"""Every scenario on several seeds, its controls, and the documented regressions (issue 9).

These are the slow tests of the suite: each scenario runs the whole robot in the simulator
(most with the depth camera rendering at 10 Hz), once per seed and once per control. All the
(scenario, seed) runs the selected tests need go into one process pool (up to the core count)
as soon as the session is collected, at the lowest priority, so that they take the cores'
idle time while the rest of the suite waits on real time (tests/scenarios/background.py);
these tests run last, and every one reads its runs.

A scenario that fails honestly — a limit set from what the behaviour should achieve that the
robot does not meet, or a control that does not fail — is marked ``xfail(strict=True)`` with
the reason, so that it shows here and turns red the day it starts to pass.
"""

from __future__ import annotations

import sys
from typing import Any

import pytest

from hexapod.scenarios.registry import scenario_names
from hexapod.scenarios.seeds import run_jobs
from tests.scenarios.background import BACKGROUND_RUNS

CI_SEEDS = (0, 1, 2)
"""Every scenario's table over seeds 0-19 is docs/scenarios.md's; CI runs three (issue 9: at
least three; two on 2026-12-24, when the suite had grown past its 20 minutes)."""
#: A scenario known to fail (below) runs on the first CI seed only: one failing seed shows it
#: still fails, and its strict xfail turns red the day that seed passes. Its table over seeds
#: 0-2 and more is docs/scenarios.md's. The three planning ones cost ≈ 90 s a seed on this
#: machine (planning-static 23 s, -dynamic 27 s, -unreachable 42 s on 2026-12-25).
KNOWN_FAILURE_SEEDS = CI_SEEDS[:1]

#: The first test waits for whatever of the runs is not done yet: 431 s with every scenario on
#: seeds 0-2 on this 2-core machine when nothing else runs, beyond the suite's 300 s a test.
pytestmark = pytest.mark.timeout(1500)

#: Scenarios that do not pass on the CI seeds, and why (measured on seeds 0-2; docs/scenarios.md
#: has the numbers). fsr-step-down and fsr-table-edge pass on seeds 0-2 since mode 3 waits for
#: and confirms contact and the FSR reads the sole's force, ransac since RANSAC ranks by
#: truncated cost and refits to convergence (scene 3: 98, 93, 90 % against 90 %; branch yard).
#: Every entry below was re-measured on seeds 0-2 on main after the merges of 2026-12-15
#: (nav2, localise, yard, rt, fair, world), the figures given per seed range.
KNOWN_FAILURES: dict[str, str] = {
    "blind-zone": (
        "seed 2 of 0-2 (19/20 of seeds 0-19 pass on 2026-12-25, no contact on any): it stops "
        "before the box, backs off 0.16 m, turns to look, then goes round the 0.4 x 0.5 m it "
        "marks by a route too long for the 75 s and ends 1.41 m from the goal, never saying "
        "'goal reached'. Runs on seeds 0-2 (KNOWN_FAILURE_RUN_SEEDS), since seeds 0-1 pass"
    ),
    "planning-dynamic": (
        "seeds 0-2: goal reached (true end 0.106-0.113 m), no contacts, one route change, but "
        "walked 1.168-1.174 × the true lower bound against 1.117-1.119 × (2026-12-22, with "
        "route commitment; 1.169-1.18 × before it)"
    ),
    "planning-static": (
        "seeds 0-2: goal reached (true end 0.104-0.114 m), no contacts, but walked 1.247-1.253 × "
        "the true lower bound against 1.117-1.119 × (2026-12-22, with route commitment; "
        "1.263-1.266 × before it) (1.05 × the ideal at the planner's 0.28 m "
        "margin): the inflation cost (5 /m, ≥ 65 out to 0.6 m) swings the route out to "
        "|y| = 1.05 m (3.67 m on the true map); 20 /m walked 1.125 × but a tibia then touched "
        "planning-dynamic's box, so 5 /m stays. The planner's own path on the true map is "
        "1.234 × (1.146 × with the cost off): above the limit before any walking "
        "(python -m hexapod.scenarios.planner_floor, docs/scenarios.md)"
    ),
    "planning-unreachable": (
        "seeds 0-2 (figures of seed 0): 'no path' in 0.025 s and 1.2 mm of true displacement "
        "over the 5 s after it (recovery turns in place, no step back), goal reached 0.12 m off "
        "after the gate opens, but walked 1.124-1.125 × the lower bound against 1.05 × (not yet "
        "taken apart on 2026-12-25, seed 0: of the 2.344 m walked, 2.107 m while the gait "
        "translated (1.011 x the 2.085 m lower bound) and 0.238 m in place: the body's sway "
        "while it turned in place (the look-around and the recovery) and stood, which the "
        "length counts; the limit's ideal counts none)"
    ),
}

#: The documented regressions (docs/architecture.md, issue 9): the scenario, the control that
#: runs the regression (name prefix) and the criterion it is documented to break (prefix).
REGRESSIONS: dict[str, tuple[str, str, str]] = {
    "no double support": ("walk", "no double support", "distance ≥"),
    "stiff servo gains": ("walk", "stiff servo gains", "distance ≥"),
    "mode 1 on the stone": ("fsr-stone", "mode 1", "all six feet carry load"),
    "mode 1 on the step": ("fsr-step-down", "mode 1", "stance feet past the edge"),
    "no balancing": ("balance", "mode 1 (no balancing)", "tilt pitch 10°"),
}
#: Regressions whose documented effect does not show (measured), and why.
KNOWN_PASSING_REGRESSIONS: dict[str, str] = {
    "no double support": "the distance loss does not reproduce: without double support the "
    "robot walks 0.99 × (imperfect sensors) and 1.01 × (ideal) the commanded distance, not "
    "≈ 15 % short as docs/architecture.md said (the walk still fails, on 10 % odometry error)",
}


#: Long runs documented in docs/scenarios.md, whose short variant runs here instead.
LONG_RUNS: dict[str, str] = {
    "planning-random": "25 goals a seed (≈ 20-50 min on this machine); planning-random-short "
    "runs the same scenes and scoring with 3 goals",
    "explore": "up to 5 minutes of robot time a seed (≈ 110 s on the field seeds); "
    "explore-short runs the same scenes and scoring for 90 s",
}


#: A known failure that fails on a later CI seed, not the first: the seeds it runs on.
KNOWN_FAILURE_RUN_SEEDS: dict[str, tuple[int, ...]] = {"blind-zone": CI_SEEDS}


def ci_seeds(name: str) -> tuple[int, ...]:
    if name in KNOWN_FAILURE_RUN_SEEDS:
        return KNOWN_FAILURE_RUN_SEEDS[name]
    return KNOWN_FAILURE_SEEDS if name in KNOWN_FAILURES else CI_SEEDS


def _param(name: str, known: dict[str, str]) -> Any:
    if name in known:
        return pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=known[name]))
    return name


def jobs_for(items: list[pytest.Item]) -> list[tuple[str, int]]:
    """The (scenario, seed) runs that these collected tests of this module need, the known
    failures first: they are the slow runs, and the pool then ends on short ones."""
    wanted: set[str] = set()
    for item in items:
        spec = getattr(item, "callspec", None)
        if spec is None or getattr(item, "module", None) is not sys.modules[__name__]:
            continue
        if "name" in spec.params:
            wanted.add(spec.params["name"])
        if "regression" in spec.params:
            wanted.add(REGRESSIONS[spec.params["regression"]][0])
    names = sorted(wanted, key=lambda n: (n not in KNOWN_FAILURES, n))
    return [(n, s) for s in CI_SEEDS for n in names if s in ci_seeds(n)]


@pytest.fixture(scope="module")
def runs(request: pytest.FixtureRequest) -> dict[str, list[dict[str, Any]]]:
    """The runs, started at the lowest priority when the session was collected
    (tests/scenarios/conftest.py), or here when nothing started them."""
    started = request.config.stash.get(BACKGROUND_RUNS, None)
    if started is not None:
        return started.wait()
    return run_jobs(jobs_for(request.session.items))


@pytest.mark.parametrize(
    "name", [_param(n, KNOWN_FAILURES) for n in scenario_names() if n not in LONG_RUNS]
)
def test_scenario_passes_on_every_ci_seed(name: str, runs: dict[str, list[dict[str, Any]]]) -> None:
    assert [r["seed"] for r in runs[name]] == list(ci_seeds(name))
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
    """The scenario, run with the regression, fails on every seed — on the criterion the
    regression is documented to break, not merely on some other one."""
    name, prefix, criterion = REGRESSIONS[regression]
    for run in runs[name]:
        matches = [c for c in run["controls"] if c["name"].startswith(prefix)]
        assert len(matches) == 1, [c["name"] for c in run["controls"]]
        control = matches[0]
        broken = [c for c in control["criteria"] if c["name"].startswith(criterion)]
        assert broken, [c["name"] for c in control["criteria"]]
        assert not control["passed"] and not all(c["passed"] for c in broken), (
            f"seed {run['seed']}: {name} meets '{criterion}' with the regression "
            f"'{regression}': {control['metrics']}"
        )
