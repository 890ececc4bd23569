"""The pytest plugin of the hexapod console (registered by the ``pytest11`` entry point, so
``pip install hexapod-console`` is enough). See docs/client.md.

Fixtures:

- ``hexapod_stack`` — robot-core (with the sim) and the console server started on free
  loopback ports by :mod:`hexapod.stack`. Stacks are shared by every test of the session that
  asks for the same options; ``@pytest.mark.hexapod(fresh=True)`` gives a test its own. A shared
  stack is stopped when the next test of the run does not ask for it (an idle simulator would
  otherwise take half a core from every test in between; a later test that asks again gets it
  started afresh) and checked gone (no process, no grandchild): a stack that had to be killed
  or left a process behind fails that test's teardown.
- ``robot`` — a :class:`hexapod.client.Robot` on that stack, or on ``--hexapod-url``.
- ``hexapod_console`` — the :class:`hexapod.client.Console` the robot came from.

The marker ``@pytest.mark.hexapod(scene="empty", config="robot.toml", seed=1, camera=True,
hardware="sim", fresh=False)`` chooses the stack (on a module: ``pytestmark = ...``).
A failing test gets the stack's log lines written while it ran attached to its report.
With ``--hexapod-url http://robot:8000`` nothing is started: ``robot`` talks to that server,
``hexapod_stack`` skips, and sim-only calls (``robot.sim.*`` on a robot without a simulator)
skip the test with the server's reason.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Generator, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from hexapod.client import Console, NotSimulated, Robot
from hexapod.client.errors import ClientError
from hexapod.stack import (
    LEFTOVER_GRACE_S,
    Stack,
    StackError,
    StackOptions,
    StackPorts,
    StopReport,
)

__all__ = ["MARKER", "StackPool", "stack_options"]

log = logging.getLogger(__name__)

MARKER = "hexapod"
_OPTIONS = ("scene", "config", "seed", "camera", "hardware", "robot_id")
LOG_SECTION_CHARS = 20_000
"""At most this much of each part's log is attached to a failing test's report."""

_OFFSETS = pytest.StashKey[tuple[Stack, dict[str, int]]]()
_USES_STACK = frozenset({"hexapod_stack", "hexapod_console", "robot"})
"""Fixtures that bring up the marker's stack (``robot`` asks for it at run time)."""
_RELEASE_AFTER = pytest.StashKey[set[str]]()
"""Node ids of the tests after which their shared stack stops (the next test does not use it)."""


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("hexapod", "hexapod console")
    group.addoption(
        "--hexapod-url",
        default=None,
        help="run the robot tests against this console server (a real or already running "
        "robot) instead of starting a stack; sim-only calls skip",
    )
    group.addoption("--hexapod-robot-id", default=None, help="robot id on --hexapod-url")
    group.addoption("--hexapod-token", default=None, help="API token for --hexapod-url")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        f"{MARKER}(scene='room', config=None, seed=None, camera=True, hardware='sim', "
        "fresh=False): the stack the hexapod_stack / robot fixtures start for this test",
    )


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(
    session: pytest.Session, config: pytest.Config, items: list[pytest.Item]
) -> None:
    """Note the tests whose shared stack the next test does not use (their teardown stops it)."""
    shared: list[StackOptions | None] = []
    for item in items:
        options: StackOptions | None = None
        if _USES_STACK.intersection(getattr(item, "fixturenames", ())):
            try:
                options, fresh = stack_options(item)
            except pytest.UsageError:  # a bad marker: the test's own setup reports it
                fresh = True
            if fresh:
                options = None
        shared.append(options)
    config.stash[_RELEASE_AFTER] = {
        item.nodeid
        for item, options, following in zip(items, shared, [*shared[1:], None], strict=True)
        if options is not None and options != following
    }


def stack_options(node: pytest.Item) -> tuple[StackOptions, bool]:
    """The StackOptions of the closest ``hexapod`` marker and whether the test wants a fresh
    stack; a clear error for an unknown marker argument."""
    marker = node.get_closest_marker(MARKER)
    kwargs: dict[str, Any] = dict(marker.kwargs) if marker else {}
    if marker and marker.args:
        if len(marker.args) > 1:
            raise pytest.UsageError(f"{node.nodeid}: @pytest.mark.hexapod takes one scene name")
        kwargs.setdefault("scene", marker.args[0])
    fresh = bool(kwargs.pop("fresh", False))
    unknown = set(kwargs) - set(_OPTIONS)
    if unknown:
        raise pytest.UsageError(
            f"{node.nodeid}: unknown @pytest.mark.hexapod argument(s) {sorted(unknown)}; "
            f"known: {', '.join((*_OPTIONS, 'fresh'))}"
        )
    if kwargs.get("config") is not None:
        kwargs["config"] = Path(kwargs["config"]).resolve()
    return StackOptions(**kwargs), fresh


@dataclass
class StackPool:
    """The session's stacks, one per distinct StackOptions (plus fresh ones per test)."""

    log_dir: Path
    shared: dict[StackOptions, Stack] = field(default_factory=dict)
    reports: list[tuple[Stack, StopReport]] = field(default_factory=list)

    def start(self, options: StackOptions) -> Stack:
        stack = Stack(self.log_dir, options, StackPorts.free())
        try:
            stack.start()
        except StackError as exc:
            report = stack.stop()
            raise StackError(f"{exc}\n{stack.logs()}\n(stopped: {report})") from exc
        return stack

    def get(self, options: StackOptions) -> Stack:
        stack = self.shared.get(options)
        if stack is not None and not all(p.alive() for p in stack.processes()):
            raise StackError(f"a shared stack died during an earlier test:\n{stack.logs()}")
        if stack is None:
            stack = self.shared[options] = self.start(options)
        return stack

    def stop(self, stack: Stack) -> str | None:
        """Stop ``stack``; a sentence saying what was wrong, None when it stopped cleanly and
        nothing of it is left."""
        report = stack.stop(grace_s=LEFTOVER_GRACE_S)
        self.reports.append((stack, report))
        gone = all(not p.alive() and not p.group_alive() for p in stack.processes())
        if report.clean and gone:
            return None
        return f"stack at {stack.url} did not stop cleanly: {report}\n{stack.logs()}"

    def release(self, options: StackOptions) -> str | None:
        """Stop the shared stack of ``options`` (the next test does not use it); see ``stop``."""
        stack = self.shared.pop(options, None)
        return None if stack is None else self.stop(stack)

    def close(self) -> list[str]:
        problems = [p for s in self.shared.values() if (p := self.stop(s)) is not None]
        self.shared.clear()
        return problems


@pytest.fixture(scope="session")
def hexapod_stacks(tmp_path_factory: pytest.TempPathFactory) -> Iterator[StackPool]:
    """The session's stack pool (started lazily); everything is stopped and checked at the end."""
    pool = StackPool(tmp_path_factory.mktemp("hexapod-logs"))
    yield pool
    problems = pool.close()
    if problems:
        pytest.fail("\n\n".join(problems), pytrace=False)


@pytest.fixture
def hexapod_stack(request: pytest.FixtureRequest, hexapod_stacks: StackPool) -> Iterator[Stack]:
    """robot-core + sim + server for this test, as the ``hexapod`` marker asks."""
    if request.config.getoption("--hexapod-url"):
        pytest.skip("--hexapod-url is given: this test needs a stack the plugin starts")
    options, fresh = stack_options(request.node)
    stack = hexapod_stacks.start(options) if fresh else hexapod_stacks.get(options)
    request.node.stash[_OFFSETS] = (stack, _log_sizes(stack))
    release_after = request.config.stash.get(_RELEASE_AFTER, set())
    try:
        yield stack
    finally:
        if fresh:
            problem = hexapod_stacks.stop(stack)
        elif request.node.nodeid in release_after:
            problem = hexapod_stacks.release(options)
        else:
            problem = None
        if problem is not None:
            pytest.fail(problem, pytrace=False)


@pytest.fixture
def hexapod_console(request: pytest.FixtureRequest) -> Iterator[Console]:
    url = request.config.getoption("--hexapod-url")
    if url is None:
        url = request.getfixturevalue("hexapod_stack").url
    with Console(url, token=request.config.getoption("--hexapod-token")) as console:
        yield console


@pytest.fixture
def robot(request: pytest.FixtureRequest, hexapod_console: Console) -> Iterator[Robot]:
    """The robot under test. On a stack the plugin started and shares, teardown leaves it as
    the next test expects: no goal, the boxes this test dropped removed, the e-stop released,
    respawned at its start (facing +x, the map afresh), mode 1. On ``--hexapod-url`` teardown
    only stops it (zero teleop, goal cancelled) and never releases an e-stop."""
    url_given = request.config.getoption("--hexapod-url") is not None
    robot_id = request.config.getoption("--hexapod-robot-id")
    if robot_id is None and not url_given:
        robot_id = request.getfixturevalue("hexapod_stack").robot_id
    bot = hexapod_console.robot(robot_id)
    if not url_given:
        _wait_for_nav(bot)
    yield bot
    _tidy(bot, simulated=not url_given)


NAV_TIMEOUT_S = 20.0
"""How long a started (or just respawned) robot may take to send its first nav status."""


def _wait_for_nav(bot: Robot) -> None:
    """Until the robot has sent its nav status (mode 5's, published at 2 Hz): a test that
    asks for it at once would otherwise meet "has sent no nav yet" (503) on a busy machine."""
    deadline = time.monotonic() + NAV_TIMEOUT_S
    while True:
        try:
            bot.nav()
            return
        except ClientError as exc:
            if exc.status != 503 or time.monotonic() > deadline:
                raise
        time.sleep(0.1)


def _tidy(bot: Robot, simulated: bool) -> None:
    steps: list[Callable[[], object]] = [lambda: bot.teleop(0.0), bot.cancel_goal]
    if simulated:
        steps += [bot.sim.reset, bot.release, bot.sim.respawn, lambda: bot.mode(1)]
    for step in steps:
        try:
            step()
        except ClientError as exc:  # a test that broke the robot already failed for it
            log.warning("tidying robot %s: %s", bot.robot_id, exc)


@pytest.hookimpl(wrapper=True)
def pytest_pyfunc_call(pyfuncitem: pytest.Function) -> Generator[None, object, object]:
    try:
        return (yield)
    except NotSimulated as exc:
        pytest.skip(f"sim-only call on a robot without a simulator: {exc.detail}")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(
    item: pytest.Item, call: pytest.CallInfo[None]
) -> Generator[None, pytest.TestReport, pytest.TestReport]:
    report = yield
    entry = item.stash.get(_OFFSETS, None)
    if entry is not None and report.failed:
        stack, sizes = entry
        for part in stack.processes():
            text = _log_since(part.log_path, sizes.get(part.name, 0))
            report.sections.append((f"hexapod {part.name} log ({part.log_path})", text))
    return report


def _log_sizes(stack: Stack) -> dict[str, int]:
    return {p.name: p.log_path.stat().st_size for p in stack.processes() if p.log_path.exists()}


def _log_since(path: Path, offset: int) -> str:
    if not path.exists():
        return "(no log)"
    with open(path, "rb") as f:
        f.seek(offset)
        text = f.read().decode(errors="replace")
    if len(text) > LOG_SECTION_CHARS:
        text = "[...]\n" + text[-LOG_SECTION_CHARS:]
    return text or "(nothing written during this test)"
