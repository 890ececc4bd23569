"""Real robot-core and server processes for integration tests, always cleaned up.

The process management is the shipped :mod:`hexapod.stack`; this adds what tests want on top:
a keep-alive httpx client returning ``httpx.Response`` objects, children running in the
checkout, and ``AssertionError`` (not ``StackTimeout``) when a wait times out.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import httpx

from hexapod import stack as _stack
from hexapod.stack import StackOptions, StackProcess, StopReport, free_port

REPO = Path(__file__).resolve().parent.parent
T = TypeVar("T")
Proc = StackProcess

__all__ = ["REPO", "Proc", "Stack", "free_port", "running_stack", "spawn", "wait_for"]


def wait_for(
    condition: Callable[[], T | None], timeout_s: float, what: str, poll_s: float = 0.02
) -> T:
    """The first truthy value of ``condition()``; AssertionError naming ``what`` on timeout."""
    try:
        return _stack.wait_for(condition, timeout_s, what, poll_s)
    except _stack.StackTimeout as exc:
        raise AssertionError(str(exc)) from None


def spawn(name: str, args: list[str], log_dir: Path) -> Proc:
    """``python *args`` run in the checkout, its output in a log file."""
    return _stack.spawn(name, args, log_dir, cwd=REPO)


@dataclass
class Stack(_stack.Stack):
    """A :class:`hexapod.stack.Stack` with an httpx client for the tests' requests."""

    http: httpx.Client = field(default_factory=lambda: httpx.Client(timeout=2.0))
    """One keep-alive client (a new httpx client per request costs ~0.1 s of SSL setup)."""

    @classmethod
    def make(cls, log_dir: Path, **options: Any) -> Stack:
        """A stack whose children run in the checkout; ``options`` are StackOptions fields."""
        return cls(log_dir, StackOptions(cwd=REPO, **options))

    @property
    def http_port(self) -> int:
        return self.ports.http

    def post(self, path: str, body: object = None) -> httpx.Response:
        return self.http.post(f"{self.url}/api/robots/{self.robot_id}/{path}", json=body)

    def get(self, path: str) -> httpx.Response:
        return self.http.get(f"{self.url}/api/robots/{self.robot_id}/{path}")

    def delete(self, path: str) -> httpx.Response:
        return self.http.delete(f"{self.url}/api/robots/{self.robot_id}/{path}")

    def stop(self, timeout_s: float = _stack.STOP_TIMEOUT_S, grace_s: float = 0.0) -> StopReport:
        report = super().stop(timeout_s, grace_s)
        self.http.close()
        return report


@contextmanager
def running_stack(
    log_dir: Path, also_connect: tuple[str, ...] = (), **options: Any
) -> Iterator[Stack]:
    """A started stack (robot online); both processes are stopped whatever happens."""
    stack = Stack.make(log_dir, **options)
    try:
        stack.start(also_connect)
        yield stack
    except BaseException:
        print(stack.logs())
        raise
    finally:
        stack.stop()
