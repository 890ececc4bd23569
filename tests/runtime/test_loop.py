"""ControlLoop: commands answered with a CommandReply, and pacing without catch-up bursts."""

from __future__ import annotations

import threading
import time
from types import SimpleNamespace

from robot_core.errors import InvalidCommand
from robot_core.messages import (
    Command,
    CommandReply,
    EStopCommand,
    GoalCommand,
    ModeCommand,
    TeleopCommand,
)
from robot_core.runtime.loop import ControlLoop


class StubCore:
    """Ticks in ``cost_s`` (``slow_s`` on the ticks in ``slow_ticks``); refuses goals at x > 5."""

    def __init__(self, period_s: float = 0.025, slow_ticks: tuple[int, ...] = ()) -> None:
        self.config = SimpleNamespace(gait=SimpleNamespace(period_s=period_s))
        self.slow_ticks = slow_ticks
        self.tick_times: list[float] = []
        self.applied: list[Command] = []
        self.events: list[str] = []
        self.now_s = 0.0
        self.holding = False
        """Whether the last tick left the joint targets unchanged (RobotCore.holding)."""
        self.targets_sent_wall_s = 0.0
        """When the last tick handed its targets over (RobotCore.targets_sent_wall_s)."""

    def submit(self, command: Command) -> None:
        if isinstance(command, GoalCommand) and command.x_m > 5:
            raise InvalidCommand("goal is outside the map")
        self.applied.append(command)

    def record_event(self, kind: str, text: str) -> None:
        self.events.append(f"{kind}: {text}")

    def tick(self) -> object:
        self.tick_times.append(time.monotonic())
        self.targets_sent_wall_s = time.time()
        if len(self.tick_times) - 1 in self.slow_ticks:
            time.sleep(0.1)
        self.now_s += self.config.gait.period_s
        return None

    def drain_events(self) -> list[object]:
        return []


def _run(loop: ControlLoop, until: int) -> None:
    stop = threading.Event()
    thread = threading.Thread(target=loop.run, args=(stop,))
    thread.start()
    try:
        deadline = time.monotonic() + 10
        while loop.ticks < until and time.monotonic() < deadline:
            time.sleep(0.005)
    finally:
        stop.set()
        thread.join(5)


def test_submit_and_wait_answers_accepted_and_refused() -> None:
    core = StubCore()
    loop = ControlLoop(core, realtime=True)  # type: ignore[arg-type]
    stop = threading.Event()
    thread = threading.Thread(target=loop.run, args=(stop,))
    thread.start()
    try:
        ok = loop.submit_and_wait(GoalCommand(x_m=1.0, y_m=0.0), timeout_s=2.0)
        refused = loop.submit_and_wait(GoalCommand(x_m=9.0, y_m=0.0), timeout_s=2.0)
        future = loop.submit_future(ModeCommand(mode=5))
        assert future.result(timeout=2.0).ok
    finally:
        stop.set()
        thread.join(5)
    assert ok.ok and ok.reason == ""
    assert not refused.ok and refused.reason == "goal is outside the map"
    assert core.events == ["refused: goal is outside the map"]
    assert [type(c) for c in core.applied] == [GoalCommand, ModeCommand]


def test_submit_and_wait_times_out_when_the_loop_does_not_run() -> None:
    core = StubCore()
    loop = ControlLoop(core, realtime=True)  # type: ignore[arg-type]
    reply = loop.submit_and_wait(GoalCommand(x_m=1.0, y_m=0.0), timeout_s=0.05)
    assert reply == CommandReply(ok=False, reason="robot-core did not apply it in 0.05 s")
    loop._apply_commands()  # the loop starts late: the abandoned command is not applied
    assert core.applied == []


def test_a_slow_tick_is_not_caught_up_in_a_burst() -> None:
    core = StubCore(slow_ticks=(10,))
    loop = ControlLoop(core, realtime=True)  # type: ignore[arg-type]
    _run(loop, until=30)
    gaps = [b - a for a, b in zip(core.tick_times[11:], core.tick_times[12:], strict=False)]
    # After the 100 ms tick (3 periods late) at most one tick follows at once; the rest are
    # on the 25 ms grid again (the old loop ran 3 ticks back to back here).
    back_to_back = sum(1 for g in gaps[:8] if g < 0.01)
    assert back_to_back <= 1, [round(g * 1000, 1) for g in gaps[:8]]
    assert loop.skipped >= 2


def _first_tick_after_a_command(core: StubCore, command: Command) -> tuple[float, ControlLoop, int]:
    """Run the loop on a 0.2 s grid, submit ``command`` 20 ms after a tick; how long it then
    waited for the tick that applied it."""
    loop = ControlLoop(core, realtime=True)  # type: ignore[arg-type]
    stop = threading.Event()
    thread = threading.Thread(target=loop.run, args=(stop,))
    thread.start()
    try:
        deadline = time.monotonic() + 10
        while loop.ticks < 2 and time.monotonic() < deadline:
            time.sleep(0.001)
        time.sleep(0.02)
        ticks = len(core.tick_times)
        sent = time.monotonic()
        loop.submit(command)
        while not core.applied and time.monotonic() < deadline:
            time.sleep(0.001)
        assert len(core.tick_times) > ticks, "the command was not applied"
        while len(core.tick_times) < ticks + 2 and time.monotonic() < deadline:
            time.sleep(0.001)  # and the tick after it
        return core.tick_times[ticks] - sent, loop, ticks
    finally:
        stop.set()
        thread.join(5)


def test_a_command_to_a_robot_holding_still_acts_at_once() -> None:
    core = StubCore(period_s=0.2)
    core.holding = True
    waited_s, loop, early = _first_tick_after_a_command(core, TeleopCommand(forward_m_s=0.1))
    assert waited_s < 0.1, f"waited {waited_s * 1e3:.0f} ms for the 0.2 s grid"
    assert loop.early_ticks == 1
    # The grid restarts at the early tick: the next tick comes about a period after it.
    assert core.tick_times[early + 1] - core.tick_times[early] >= 0.1


def test_while_the_legs_move_a_command_waits_for_the_grid() -> None:
    core = StubCore(period_s=0.2)  # holding False: a tick sooner would speed the servos up
    waited_s, loop, _ = _first_tick_after_a_command(core, TeleopCommand(forward_m_s=0.1))
    # (A tick-to-tick gap is no measure here: on a loaded machine the tick before may start
    # late; the wait from the command is, unless this thread overslept its 20 ms.)
    assert loop.early_ticks == 0
    assert waited_s > 0.05, f"applied {waited_s * 1e3:.0f} ms after it was sent"


def test_an_estop_acts_at_once_even_while_the_legs_move() -> None:
    core = StubCore(period_s=0.2)
    waited_s, loop, _ = _first_tick_after_a_command(core, EStopCommand(engaged=True))
    assert waited_s < 0.1, f"the e-stop waited {waited_s * 1e3:.0f} ms"
    assert loop.early_ticks == 1


def test_a_stream_of_commands_to_a_standing_robot_gets_no_two_early_ticks_in_a_row() -> None:
    core = StubCore(period_s=0.2)
    core.holding = True
    loop = ControlLoop(core, realtime=True)  # type: ignore[arg-type]
    stop = threading.Event()
    thread = threading.Thread(target=loop.run, args=(stop,))
    thread.start()
    try:
        deadline = time.monotonic() + 10
        while len(core.tick_times) < 2 and time.monotonic() < deadline:
            time.sleep(0.001)
        loop.submit(TeleopCommand(forward_m_s=0.1))
        while loop.early_ticks < 1 and time.monotonic() < deadline:
            time.sleep(0.001)
        early = len(core.tick_times) - 1
        loop.submit(TeleopCommand(forward_m_s=0.1))  # right after the early tick
        while len(core.applied) < 2 and time.monotonic() < deadline:
            time.sleep(0.001)
    finally:
        stop.set()
        thread.join(5)
    assert loop.early_ticks == 1, "the second command waited for the grid"
    gap_s = core.tick_times[early + 1] - core.tick_times[early]
    assert gap_s >= 0.1, f"the next tick came {gap_s * 1e3:.0f} ms after the early one"
