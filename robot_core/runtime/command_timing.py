"""When each command arrived, was applied and had its tick done (for latency measurements).

:class:`~robot_core.runtime.loop.ControlLoop` stamps every command it is handed (wall clock,
``time.time()``, so a client on the same machine can line its own stamps up with them) and
keeps the newest :data:`MAX_TIMINGS` as :class:`CommandTiming` records. ``hexapod core
--trace-commands FILE`` writes them as JSON lines when robot-core stops; the latency benchmark
joins them with its own request times by the command's ``seq`` to show where a teleop
command's time goes (HTTP + server + Zenoh → wait for the tick → the tick up to the targets'
hand-over to the hardware → the hardware's step).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

#: Command timings kept by a loop (bounded: the oldest are dropped).
MAX_TIMINGS = 2000


@dataclass(frozen=True)
class CommandTiming:
    """One command's way through the loop (wall-clock seconds, ``time.time()``)."""

    command: str
    """The command's message type (``TeleopCommand``, ...): a label for reports."""
    seq: int
    """The command's own sequence number (set by the console that sent it)."""
    received_wall_s: float
    """Handed to the loop (the bus callback's enqueue)."""
    tick_started_wall_s: float
    """The start of the tick that applied it."""
    targets_sent_wall_s: float
    """When that tick handed its joint targets to the hardware (``RobotCore.hardware.step``
    called): the command's effect leaves robot-core here."""
    tick_done_wall_s: float
    """The end of that tick, after the hardware's step (the sim's physics and, on one tick in
    four, its depth camera's rendering); its state is published right after."""
    state_seq: int
    """The sequence number of the state that tick produced (-1: none)."""

    @property
    def wait_s(self) -> float:
        """How long the command waited for its tick."""
        return self.tick_started_wall_s - self.received_wall_s

    @property
    def tick_s(self) -> float:
        return self.tick_done_wall_s - self.tick_started_wall_s

    @property
    def to_targets_s(self) -> float:
        """The tick's own work up to the hand-over: mode, gait, IK."""
        return self.targets_sent_wall_s - self.tick_started_wall_s

    @property
    def hardware_step_s(self) -> float:
        """The hardware's step after the hand-over (physics and rendering in the sim)."""
        return self.tick_done_wall_s - self.targets_sent_wall_s


def write_timings(path: Path, timings: Iterable[CommandTiming]) -> int:
    """Write ``timings`` as JSON lines to ``path``; returns how many."""
    lines = [json.dumps(dataclasses.asdict(t)) for t in timings]
    path.write_text("".join(line + "\n" for line in lines))
    return len(lines)


def read_timings(path: Path) -> list[CommandTiming]:
    """The records :func:`write_timings` wrote (``ValueError`` naming a bad line)."""
    out = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        try:
            out.append(CommandTiming(**json.loads(line)))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}:{number}: not a command timing: {exc}") from exc
    return out
