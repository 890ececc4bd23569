"""Runs ``test_scenario_seeds.py``'s scenarios in the background from the moment the session
is collected, and its tests last (why: ``background.py``)."""

from __future__ import annotations

import pytest

from tests.scenarios.background import BACKGROUND_RUNS, BackgroundRuns

SEED_TESTS = "test_scenario_seeds.py"


def _is_seed_test(item: pytest.Item) -> bool:
    return item.path.name == SEED_TESTS


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    items.sort(key=_is_seed_test)  # stable: every other test keeps its place


def pytest_collection_finish(session: pytest.Session) -> None:
    if session.config.option.collectonly:
        return
    seed_tests = [item for item in session.items if _is_seed_test(item)]
    if not seed_tests:
        return
    jobs = seed_tests[0].module.jobs_for(session.items)  # type: ignore[attr-defined]
    if jobs:
        session.config.stash[BACKGROUND_RUNS] = BackgroundRuns(jobs)


def pytest_sessionfinish(session: pytest.Session) -> None:
    started = session.config.stash.get(BACKGROUND_RUNS, None)
    if started is not None:
        started.stop()
