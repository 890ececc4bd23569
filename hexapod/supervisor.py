"""Keep the demo's processes running: a part that dies is restarted, with a back-off.

:class:`Backoff` is the pure rule (how long to wait before the n-th restart in a row);
:class:`Supervised` owns one child process and restarts it through :meth:`Supervised.poll`,
which the launcher calls a few times a second. A part that stayed up for
:data:`STABLE_AFTER_S` counts as healthy again (its back-off starts over). Every exit and
restart is logged, so the terminal says which part went down and when it came back.
"""

from __future__ import annotations

import logging
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass, field

log = logging.getLogger(__name__)

#: Seconds a restarted process must stay up before its back-off starts over.
STABLE_AFTER_S = 30.0


@dataclass(frozen=True)
class Backoff:
    """Delay before the ``n``-th restart in a row (n = 1, 2, ...): first, doubling, capped."""

    first_s: float = 0.2
    factor: float = 2.0
    max_s: float = 10.0

    def __post_init__(self) -> None:
        if not (0 < self.first_s <= self.max_s and self.factor >= 1):
            raise ValueError("backoff needs 0 < first_s ≤ max_s and factor ≥ 1")

    def delay_s(self, n: int) -> float:
        if n < 1:
            raise ValueError(f"restart number must be ≥ 1, not {n}")
        return float(min(self.max_s, self.first_s * self.factor ** (n - 1)))


Spawn = Callable[[list[str]], "subprocess.Popen[bytes]"]


@dataclass
class Supervised:
    """One child process of the demo, restarted with :class:`Backoff` when it exits."""

    name: str
    command: list[str]
    spawn: Spawn = subprocess.Popen
    backoff: Backoff = field(default_factory=Backoff)
    clock: Callable[[], float] = time.monotonic
    process: subprocess.Popen[bytes] | None = None
    restarts: int = 0
    """Restarts in a row (reset once the process stayed up for STABLE_AFTER_S)."""
    total_restarts: int = 0
    started_at: float = 0.0
    restart_at: float | None = None

    def start(self) -> None:
        self.process = self.spawn(self.command)
        self.started_at = self.clock()
        self.restart_at = None
        log.info("%s started (pid %d)", self.name, self.process.pid)

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def poll(self) -> None:
        """Notice an exit (schedule the restart) or carry out a restart that is due."""
        now = self.clock()
        if self.process is None:
            return
        if self.restart_at is None:
            code = self.process.poll()
            if code is None:
                if self.restarts and now - self.started_at >= STABLE_AFTER_S:
                    self.restarts = 0
                return
            self.restarts += 1
            delay = self.backoff.delay_s(self.restarts)
            self.restart_at = now + delay
            log.error(
                "%s exited with %s after %.1f s: restarting in %.1f s (restart %d in a row)",
                self.name, code, now - self.started_at, delay, self.restarts,
            )  # fmt: skip
            return
        if now >= self.restart_at:
            self.total_restarts += 1
            log.warning("%s: restarting", self.name)
            self.start()
