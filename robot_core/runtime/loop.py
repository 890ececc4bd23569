"""ControlLoop: runs a RobotCore in real time, fed by commands from other threads.

The loop is the one place that owns wall-clock time. Commands arrive from any thread (bus
callbacks) through :meth:`ControlLoop.submit` (fire and forget) or
:meth:`ControlLoop.submit_future` / :meth:`ControlLoop.submit_and_wait` (answered with a
:class:`CommandReply`), which only enqueue; they are validated and applied at the start of the
next tick, on the loop's thread. An invalid command is reported as an ``Event`` (and, when
asked for, as ``CommandReply(ok=False, reason=…)``) and changes nothing.

Pacing: ticks are due every ``gait.period_s`` on a fixed grid of deadlines. A tick that ends
late is followed at once by the next one only when it is due; deadlines that were missed
altogether are skipped (the grid keeps its phase) rather than caught up in a burst of
back-to-back ticks, which would apply several periods of gait to the servos at once.
"""

from __future__ import annotations

import logging
import math
import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout

from robot_core.errors import EStopLatched, InvalidCommand
from robot_core.messages import Command, CommandReply, Event, Refusal, RobotState
from robot_core.runtime.core import RobotCore

log = logging.getLogger(__name__)

TickCallback = Callable[[RobotState, list[Event]], None]


class ControlLoop:
    def __init__(self, core: RobotCore, realtime: bool = True) -> None:
        self.core = core
        self.realtime = realtime
        self._commands: queue.SimpleQueue[tuple[Command, Future[CommandReply] | None]] = (
            queue.SimpleQueue()
        )
        self.overruns = 0
        """Ticks that ended after the next deadline."""
        self.skipped = 0
        """Deadlines skipped because the loop was more than a period behind."""
        self.ticks = 0
        self.tick_durations_s: list[float] = []
        """Wall time of the last ticks (tick + on_tick), for measurements (bounded)."""
        self._window_s: list[float] = []
        self._window_overruns = 0

    def submit(self, command: Command) -> None:
        """Queue a command for the next tick (thread-safe, never blocks)."""
        self._commands.put((command, None))

    def submit_future(self, command: Command) -> Future[CommandReply]:
        """Queue a command; the future resolves on the loop thread once it was applied or
        refused (thread-safe, never blocks). Its done-callbacks run on the loop thread."""
        future: Future[CommandReply] = Future()
        self._commands.put((command, future))
        return future

    def submit_and_wait(self, command: Command, timeout_s: float) -> CommandReply:
        """Queue a command and wait for robot-core's answer; ``ok=False`` with a reason when
        it was refused or not applied within ``timeout_s`` (never call it from the loop)."""
        future = self.submit_future(command)
        try:
            return future.result(timeout=timeout_s)
        except FutureTimeout:
            future.cancel()
            return CommandReply(ok=False, reason=f"robot-core did not apply it in {timeout_s} s")

    def _apply_commands(self) -> None:
        while True:
            try:
                command, future = self._commands.get_nowait()
            except queue.Empty:
                return
            if future is not None and not future.set_running_or_notify_cancel():
                continue  # the caller gave up: do not apply it late
            try:
                self.core.submit(command)
            except InvalidCommand as exc:
                self.core.record_event("refused", str(exc))
                refusal = (
                    Refusal.ESTOP_LATCHED if isinstance(exc, EStopLatched) else Refusal.INVALID
                )
                reply = CommandReply(
                    ok=False, reason=str(exc), refusal=refusal, stamp_s=self.core.now_s
                )
            else:
                reply = CommandReply(ok=True, stamp_s=self.core.now_s)
            if future is not None:
                future.set_result(reply)

    def run(self, stop: threading.Event, on_tick: TickCallback | None = None) -> None:
        """Tick until ``stop`` is set, at the gait rate in real time (or flat out)."""
        period = self.core.config.gait.period_s
        next_deadline = time.monotonic()
        while not stop.is_set():
            started = time.monotonic()
            self._apply_commands()
            state = self.core.tick()
            self.ticks += 1
            if on_tick is not None:
                on_tick(state, self.core.drain_events())
            self._record(time.monotonic() - started)
            if not self.realtime:
                continue
            next_deadline += period
            now = time.monotonic()
            delay = next_deadline - now
            if delay > 0:
                stop.wait(delay)
                continue
            self.overruns += 1
            self._window_overruns += 1
            if -delay >= period:  # a whole period behind: skip the missed deadlines
                missed = math.floor(-delay / period)
                self.skipped += missed
                next_deadline += missed * period

    def take_window(self) -> tuple[list[float], int]:
        """The tick durations and overruns since the last call (call on the loop's thread,
        e.g. from ``on_tick``; the latest tick's duration is in the next window)."""
        window, overruns = self._window_s, self._window_overruns
        self._window_s, self._window_overruns = [], 0
        return window, overruns

    def _record(self, duration_s: float) -> None:
        self.tick_durations_s.append(duration_s)
        if len(self._window_s) < 200_000:
            self._window_s.append(duration_s)
        if len(self.tick_durations_s) > 20_000:
            del self.tick_durations_s[:10_000]
