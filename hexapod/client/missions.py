"""A mission (ordered mode-5 waypoints, optionally looping) sent by the client: its progress,
cancelling it, and how waiting for it ended (``POST/GET/DELETE /api/robots/{id}/mission``)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import msgspec

from hexapod.client import plans
from hexapod.client.goals import NO_PATH, SEEN_WITHIN_S
from hexapod.client.plans import WALL_FACTOR
from hexapod.client.protocol import Plan, Sleep, call
from robot_core.messages import Mode

if TYPE_CHECKING:
    from hexapod.client.robot import Robot

__all__ = [
    "MissionHandle",
    "MissionOutcome",
    "MissionProgress",
    "MissionResult",
    "MissionTracker",
    "cancel_mission",
    "mission_progress",
    "start_mission",
    "wait_mission",
]

XY = tuple[float, float]
EVENT_KINDS = ("mission", "goal")
"""Event kinds whose newest text explains a mission that ended early."""


@dataclass(frozen=True)
class MissionProgress:
    """``GET /api/robots/{id}/mission``: the mission as robot-core's nav status shows it."""

    robot_id: str
    active: bool
    waypoints_xy_m: tuple[XY, ...]
    index: int
    """The waypoint being walked to (``len(waypoints_xy_m)`` once a mission is complete)."""
    loop: bool
    laps: int
    """Completed passes over every waypoint."""
    visited: tuple[int, ...]
    """Waypoint indices in the order they were reached (the last 100)."""
    status: str
    detail: str


class MissionOutcome(Enum):
    COMPLETED = "completed"
    """Every waypoint reached (a looping mission: the laps waited for)."""
    NO_PATH = "no path"
    CANCELLED = "cancelled"
    """Cancelled, replaced by another goal or mission, or stopped by robot-core."""
    TIMED_OUT = "timed out"


@dataclass(frozen=True)
class MissionResult:
    outcome: MissionOutcome
    reason: str
    progress: MissionProgress | None
    """The last progress seen."""
    elapsed_robot_s: float

    @property
    def completed(self) -> bool:
        return self.outcome is MissionOutcome.COMPLETED


def _same(a: tuple[XY, ...], b: tuple[XY, ...]) -> bool:
    return len(a) == len(b) and all(math.dist(p, q) <= 1e-6 for p, q in zip(a, b, strict=True))


@dataclass
class MissionTracker:
    """The pure verdict on a mission from successive progress readings (no I/O)."""

    waypoints_xy_m: tuple[XY, ...]
    loop: bool
    accepted_robot_s: float
    seen: bool = False

    def verdict(self, p: MissionProgress, elapsed: float, laps: int) -> MissionResult | None:
        """The outcome, None while undecided; ``laps``: how many a looping mission must do."""
        ours = _same(p.waypoints_xy_m, self.waypoints_xy_m)
        if not self.seen:
            if not ours:  # the nav status from before the mission (published at 2 Hz)
                if elapsed <= SEEN_WITHIN_S:
                    return None
                text = f"robot-core never reported the mission ({p.status})"
                return MissionResult(MissionOutcome.CANCELLED, text, p, elapsed)
            self.seen = True
        if not ours:
            text = "mission ended" if not p.waypoints_xy_m else "replaced by another mission"
            return MissionResult(MissionOutcome.CANCELLED, text, p, elapsed)
        n = len(self.waypoints_xy_m)
        if (not self.loop and p.index >= n) or (self.loop and p.laps >= laps):
            text = f"{len(p.visited)} waypoints reached" + (f", {p.laps} laps" if self.loop else "")
            return MissionResult(MissionOutcome.COMPLETED, text, p, elapsed)
        if p.status == NO_PATH:
            text = f"waypoint {p.index + 1}: {p.detail or 'no path'}"
            return MissionResult(MissionOutcome.NO_PATH, text, p, elapsed)
        return None


def mission_progress(base: str) -> Plan[MissionProgress]:
    """The mission's progress (NotOnline before robot-core's first nav status: 503)."""
    return msgspec.convert((yield from call("GET", f"{base}/mission")), MissionProgress)


def start_mission(
    base: str,
    waypoints_xy_m: tuple[XY, ...],
    loop: bool,
    tolerance_m: float | None,
    mode5: bool,
) -> Plan[float]:
    """Start the mission (pressing R2 first when ``mode5`` and the robot is in another mode);
    the robot clock when it was accepted. :class:`Refused` naming the refused waypoint."""
    if mode5 and (yield from plans.state(base)).mode != Mode.PLANNING:
        yield from plans.mode(base, Mode.PLANNING, 5.0)
    accepted_s = (yield from plans.state(base)).stamp_s
    body: dict[str, object] = {"waypoints_xy_m": [list(p) for p in waypoints_xy_m], "loop": loop}
    if tolerance_m is not None:
        body["tolerance_m"] = tolerance_m
    yield from call("POST", f"{base}/mission", body)
    return accepted_s


def cancel_mission(base: str) -> Plan[None]:
    yield from call("DELETE", f"{base}/mission")


def wait_mission(
    base: str,
    tracker: MissionTracker,
    timeout_s: float,
    laps: int,
    poll_s: float,
    wall_factor: float,
    on_progress: Callable[[MissionProgress], object] | None = None,
) -> Plan[MissionResult]:
    """Until the mission is complete (``laps`` laps of a looping one), has no path, or is gone;
    TIMED_OUT after ``timeout_s`` robot seconds (capped at ``wall_factor × timeout_s`` wall).
    ``on_progress`` is called with every progress read (to report it while it walks)."""
    if tracker.loop and laps < 1:
        raise ValueError("a looping mission never completes by itself: wait(laps=n) with n ≥ 1")
    wall_deadline = time.monotonic() + wall_factor * timeout_s
    while True:
        elapsed = (yield from plans.state(base)).stamp_s - tracker.accepted_robot_s
        progress = yield from mission_progress(base)
        if on_progress is not None:
            on_progress(progress)
        result = tracker.verdict(progress, elapsed, laps)
        if result is not None:
            if result.outcome is MissionOutcome.CANCELLED:
                said = yield from plans.last_event_text(base, EVENT_KINDS)
                if said:
                    reason = f"{result.reason}: {said}"
                    result = MissionResult(result.outcome, reason, progress, elapsed)
            return result
        if elapsed > timeout_s or time.monotonic() > wall_deadline:
            where = f"{progress.status}: {progress.detail}" if progress.detail else progress.status
            text = (
                f"mission at waypoint {progress.index + 1} of {len(tracker.waypoints_xy_m)} "
                f"after {elapsed:.1f} s robot time ({where})"
            )
            return MissionResult(MissionOutcome.TIMED_OUT, text, progress, elapsed)
        yield Sleep(poll_s)


class MissionHandle:
    """Returned by :meth:`Robot.mission` once robot-core accepted the mission."""

    def __init__(
        self, robot: Robot, waypoints_xy_m: tuple[XY, ...], loop: bool, accepted_robot_s: float
    ) -> None:
        self.robot = robot
        self.tracker = MissionTracker(waypoints_xy_m, loop, accepted_robot_s)

    @property
    def waypoints_xy_m(self) -> tuple[XY, ...]:
        return self.tracker.waypoints_xy_m

    def progress(self) -> MissionProgress:
        return self.robot.transport.run(mission_progress(self.robot.base))

    def cancel(self) -> None:
        """Cancel the mission and its current goal."""
        self.robot.transport.run(cancel_mission(self.robot.base))

    def wait(
        self,
        timeout_s: float,
        laps: int = 1,
        poll_s: float = 0.25,
        wall_factor: float = WALL_FACTOR,
        on_progress: Callable[[MissionProgress], object] | None = None,
    ) -> MissionResult:
        """Until every waypoint is reached (a looping mission: ``laps`` laps), no path, or the
        mission gone. ``timeout_s`` counts on the robot's clock from the mission's start, like
        :meth:`GoalHandle.wait`; never raises on a timeout: the outcome says TIMED_OUT.
        ``on_progress(progress)`` is called at every poll."""
        r = self.robot
        plan = wait_mission(r.base, self.tracker, timeout_s, laps, poll_s, wall_factor, on_progress)
        return r.transport.run(plan)
