"""ControlLoop: runs a RobotCore in real time, fed by commands from other threads.

The loop is the one place that owns wall-clock time. Commands arrive from any thread (bus
callbacks) through :meth:`ControlLoop.submit`, which only enqueues; they are validated and
applied at the start of the next tick, on the loop's thread. An invalid command is reported
as an ``Event`` and changes nothing.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable

from robot_core.errors import InvalidCommand
from robot_core.messages import Command, Event, RobotState
from robot_core.runtime.core import RobotCore

log = logging.getLogger(__name__)

TickCallback = Callable[[RobotState, list[Event]], None]


class ControlLoop:
    def __init__(self, core: RobotCore, realtime: bool = True) -> None:
        self.core = core
        self.realtime = realtime
        self._commands: queue.SimpleQueue[Command] = queue.SimpleQueue()
        self.overruns = 0
        self.ticks = 0

    def submit(self, command: Command) -> None:
        """Queue a command for the next tick (thread-safe, never blocks)."""
        self._commands.put(command)

    def _apply_commands(self) -> None:
        while True:
            try:
                command = self._commands.get_nowait()
            except queue.Empty:
                return
            try:
                self.core.submit(command)
            except InvalidCommand as exc:
                self.core.record_event("refused", str(exc))

    def run(self, stop: threading.Event, on_tick: TickCallback | None = None) -> None:
        """Tick until ``stop`` is set, at the gait rate in real time (or flat out)."""
        period = self.core.config.gait.period_s
        next_deadline = time.monotonic()
        while not stop.is_set():
            self._apply_commands()
            state = self.core.tick()
            self.ticks += 1
            if on_tick is not None:
                on_tick(state, self.core.drain_events())
            if not self.realtime:
                continue
            next_deadline += period
            delay = next_deadline - time.monotonic()
            if delay > 0:
                stop.wait(delay)
            else:
                self.overruns += 1
                if delay < -5 * period:  # far behind: do not try to catch up in a burst
                    next_deadline = time.monotonic()
