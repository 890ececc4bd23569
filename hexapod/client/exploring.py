""" "Map the room" sent by the client: its progress, stopping it, and how waiting for it ended
(``POST/GET/DELETE /api/robots/{id}/explore``)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import msgspec

from hexapod.client import plans
from hexapod.client.goals import SEEN_WITHIN_S
from hexapod.client.plans import WALL_FACTOR
from hexapod.client.protocol import Plan, Sleep, call
from robot_core.messages import Mode

if TYPE_CHECKING:
    from hexapod.client.robot import Robot

__all__ = [
    "ExploreHandle",
    "ExploreOutcome",
    "ExploreProgress",
    "ExploreResult",
    "ExploreTracker",
    "explore_progress",
    "start_explore",
    "stop_explore",
    "wait_explore",
]

EVENT_KINDS = ("explore", "goal", "mission")
"""Event kinds whose newest text explains an exploration that ended early."""


@dataclass(frozen=True)
class ExploreProgress:
    """``GET /api/robots/{id}/explore``: the exploration as robot-core's nav status shows it."""

    robot_id: str
    active: bool
    detail: str
    """In words: "to frontier 3 at (1.20, -0.40) m, 5 left", "done: …" (empty: none)."""
    frontier_goals: int
    frontiers_left: int
    known_free_m2: float
    status: str
    """The navigator's (``recovering`` while it looks around first, ``following``, …)."""


class ExploreOutcome(Enum):
    DONE = "done"
    """Ended by itself: no reachable frontier left (or its bound on frontier goals)."""
    STOPPED = "stopped"
    """Stopped, or replaced by a goal or a mission."""
    TIMED_OUT = "timed out"


@dataclass(frozen=True)
class ExploreResult:
    outcome: ExploreOutcome
    reason: str
    progress: ExploreProgress | None
    """The last progress seen."""
    elapsed_robot_s: float

    @property
    def done(self) -> bool:
        return self.outcome is ExploreOutcome.DONE


@dataclass
class ExploreTracker:
    """The pure verdict on an exploration from successive progress readings (no I/O)."""

    accepted_robot_s: float
    seen: bool = False

    def observe(self, p: ExploreProgress) -> ExploreProgress:
        """A progress read outside :meth:`verdict` (``handle.progress()``): once it shows the
        exploration active, a later inactive one is its end, not a status from before it."""
        self.seen = self.seen or p.active
        return p

    def verdict(self, p: ExploreProgress, elapsed: float) -> ExploreResult | None:
        if not self.seen:
            # Until it shows as active, a nav status is from before it (published at 2 Hz; a
            # previous exploration's "done: …" included).
            if not p.active:
                if elapsed <= SEEN_WITHIN_S:
                    return None
                text = f"robot-core never reported the exploration ({p.status})"
                return ExploreResult(ExploreOutcome.STOPPED, text, p, elapsed)
            self.seen = True
        if p.active:
            return None
        if p.detail:  # ended by itself: robot-core keeps its last word
            return ExploreResult(ExploreOutcome.DONE, p.detail, p, elapsed)
        return ExploreResult(ExploreOutcome.STOPPED, "exploration ended", p, elapsed)


def explore_progress(base: str) -> Plan[ExploreProgress]:
    """The exploration's progress (NotOnline before robot-core's first nav status: 503)."""
    return msgspec.convert((yield from call("GET", f"{base}/explore")), ExploreProgress)


def start_explore(base: str, mode5: bool) -> Plan[float]:
    """Start mapping the room (pressing R2 first when ``mode5`` and the robot is in another
    mode); the robot clock when it was accepted."""
    if mode5 and (yield from plans.state(base)).mode != Mode.PLANNING:
        yield from plans.mode(base, Mode.PLANNING, 5.0)
    accepted_s = (yield from plans.state(base)).stamp_s
    yield from call("POST", f"{base}/explore")
    return accepted_s


def stop_explore(base: str) -> Plan[None]:
    yield from call("DELETE", f"{base}/explore")


def wait_explore(
    base: str,
    tracker: ExploreTracker,
    timeout_s: float,
    poll_s: float,
    wall_factor: float,
    on_progress: Callable[[ExploreProgress], object] | None = None,
) -> Plan[ExploreResult]:
    """Until the exploration ends (DONE by itself, or STOPPED); TIMED_OUT after ``timeout_s``
    robot seconds (capped at ``wall_factor × timeout_s`` wall); it keeps exploring then."""
    wall_deadline = time.monotonic() + wall_factor * timeout_s
    while True:
        elapsed = (yield from plans.state(base)).stamp_s - tracker.accepted_robot_s
        progress = yield from explore_progress(base)
        if on_progress is not None:
            on_progress(progress)
        result = tracker.verdict(progress, elapsed)
        if result is not None:
            if result.outcome is ExploreOutcome.STOPPED:
                said = yield from plans.last_event_text(base, EVENT_KINDS)
                if said:
                    reason = f"{result.reason}: {said}"
                    result = ExploreResult(result.outcome, reason, progress, elapsed)
            return result
        if elapsed > timeout_s or time.monotonic() > wall_deadline:
            text = (
                f"still exploring after {elapsed:.1f} s robot time "
                f"({progress.detail or progress.status})"
            )
            return ExploreResult(ExploreOutcome.TIMED_OUT, text, progress, elapsed)
        yield Sleep(poll_s)


class ExploreHandle:
    """Returned by :meth:`Robot.explore` once robot-core accepted the exploration."""

    def __init__(self, robot: Robot, accepted_robot_s: float) -> None:
        self.robot = robot
        self.tracker = ExploreTracker(accepted_robot_s)

    def progress(self) -> ExploreProgress:
        return self.tracker.observe(self.robot.transport.run(explore_progress(self.robot.base)))

    def stop(self) -> None:
        """Stop mapping (and the frontier goal being walked to)."""
        self.robot.transport.run(stop_explore(self.robot.base))

    def wait(
        self,
        timeout_s: float,
        poll_s: float = 0.5,
        wall_factor: float = WALL_FACTOR,
        on_progress: Callable[[ExploreProgress], object] | None = None,
    ) -> ExploreResult:
        """Until no reachable frontier is left (DONE) or it is stopped; ``timeout_s`` counts on
        the robot's clock from the start; never raises on a timeout: the outcome says
        TIMED_OUT. ``on_progress(progress)`` is called at every poll."""
        r = self.robot
        plan = wait_explore(r.base, self.tracker, timeout_s, poll_s, wall_factor, on_progress)
        return r.transport.run(plan)
