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
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout

from robot_core.errors import EStopLatched, InvalidCommand
from robot_core.messages import (
    Command,
    CommandReply,
    EStopCommand,
    Event,
    Refusal,
    RobotState,
)
from robot_core.runtime.command_timing import MAX_TIMINGS, CommandTiming
from robot_core.runtime.core import RobotCore

log = logging.getLogger(__name__)

TickCallback = Callable[[RobotState, list[Event]], None]


class ControlLoop:
    def __init__(self, core: RobotCore, realtime: bool = True) -> None:
        self.core = core
        self.realtime = realtime
        self._commands: queue.SimpleQueue[tuple[Command, Future[CommandReply] | None, float]] = (
            queue.SimpleQueue()
        )
        self._wake = threading.Event()
        """Set by every submit: the loop waiting for its next deadline looks at the command."""
        self._urgent = False
        """An engaging e-stop is waiting (it acts at once, whatever the robot does)."""
        self.early_ticks = 0
        self._last_was_early = False
        """Ticks run before their deadline for a command (the grid then restarts there)."""
        self.command_timings: deque[CommandTiming] = deque(maxlen=MAX_TIMINGS)
        """When the newest commands arrived, were applied and had their tick done."""
        self._applied: list[tuple[Command, float]] = []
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
        self._commands.put((command, None, time.time()))
        self._woken_by(command)

    def submit_future(self, command: Command) -> Future[CommandReply]:
        """Queue a command; the future resolves on the loop thread once it was applied or
        refused (thread-safe, never blocks). Its done-callbacks run on the loop thread."""
        future: Future[CommandReply] = Future()
        self._commands.put((command, future, time.time()))
        self._woken_by(command)
        return future

    def _woken_by(self, command: Command) -> None:
        if isinstance(command, EStopCommand) and command.engaged:
            self._urgent = True
        self._wake.set()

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
        self._urgent = False
        while True:
            try:
                command, future, received_wall_s = self._commands.get_nowait()
            except queue.Empty:
                return
            if future is not None and not future.set_running_or_notify_cancel():
                continue  # the caller gave up: do not apply it late
            self._applied.append((command, received_wall_s))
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
            started_wall = time.time()
            self._apply_commands()
            state = self.core.tick()
            self.ticks += 1
            if self._applied:
                self._record_commands(started_wall, state)
            if on_tick is not None:
                on_tick(state, self.core.drain_events())
            self._record(time.monotonic() - started)
            if not self.realtime:
                continue
            next_deadline += period
            now = time.monotonic()
            delay = next_deadline - now
            if delay > 0:
                early = self._wait_for(next_deadline, stop)
                if early:
                    next_deadline = time.monotonic()  # ticked early: the grid starts here
                self._last_was_early = early
                continue
            self._last_was_early = False
            self.overruns += 1
            self._window_overruns += 1
            if -delay >= period:  # a whole period behind: skip the missed deadlines
                missed = math.floor(-delay / period)
                self.skipped += missed
                next_deadline += missed * period

    def _wait_for(self, deadline_s: float, stop: threading.Event) -> bool:
        """Sleep until ``deadline_s`` (monotonic), or less: True when a command that should
        act at once arrived first — the robot holds still (a tick sooner moves no servo
        faster) or it is an e-stop (which freezes the gait). Never two early ticks in a row
        but for e-stops: a stream of commands to a standing robot cannot run the loop (and
        robot-core's clock, the sim's physics) faster than twice the tick rate."""
        while not stop.is_set():
            holding = self.core.holding and not self._last_was_early
            if (self._urgent or (holding and not self._commands.empty())) and (
                time.monotonic() < deadline_s
            ):
                self.early_ticks += 1
                return True
            remaining = deadline_s - time.monotonic()
            if remaining <= 0:
                return False
            # Woken by submit, by the deadline, or after one period at most (to see ``stop``).
            self._wake.wait(min(remaining, self.core.config.gait.period_s))
            self._wake.clear()
        return False

    def _record_commands(self, started_wall_s: float, state: RobotState | None) -> None:
        done = time.time()
        state_seq = state.seq if state is not None else -1
        for command, received in self._applied:
            self.command_timings.append(
                CommandTiming(
                    type(command).__name__,
                    command.seq,
                    received,
                    started_wall_s,
                    self.core.targets_sent_wall_s,
                    done,
                    state_seq,
                )
            )
        self._applied.clear()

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
