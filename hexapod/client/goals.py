"""A mode-5 goal sent by the client, and how waiting for it ended."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import msgspec

from hexapod.client import plans
from hexapod.client.errors import ServerError
from hexapod.client.plans import WALL_FACTOR
from hexapod.client.protocol import Plan, Sleep, call
from robot_core.messages import NavStatus

if TYPE_CHECKING:
    from hexapod.client.robot import Robot

__all__ = ["GoalHandle", "GoalOutcome", "GoalResult", "GoalTracker", "nav_status", "wait_goal"]

#: NavStatus.status values robot-core publishes (robot_core.navigation.navigator.NavState).
REACHED = "goal reached"
NO_PATH = "no path"
SEEN_WITHIN_S = 5.0
"""Robot-clock seconds robot-core has to show an accepted goal in its nav status."""


class GoalOutcome(Enum):
    REACHED = "reached"
    NO_PATH = "no path"
    CANCELLED = "cancelled"
    TIMED_OUT = "timed out"


@dataclass(frozen=True)
class GoalResult:
    outcome: GoalOutcome
    reason: str
    """robot-core's detail for NO_PATH; what happened otherwise."""
    nav: NavStatus | None
    """The last navigation status seen."""
    elapsed_robot_s: float
    """Robot-clock seconds from the goal's acceptance to the outcome."""

    @property
    def reached(self) -> bool:
        return self.outcome is GoalOutcome.REACHED


def nav_status(payload: object) -> NavStatus:
    return msgspec.convert(payload, NavStatus)


@dataclass
class GoalTracker:
    """The pure verdict on a goal from successive nav statuses (no I/O)."""

    xy_m: tuple[float, float]
    tolerance_m: float
    accepted_robot_s: float
    seen: bool = False
    """Whether a NavStatus with this goal has arrived (before that, an older status)."""

    def no_status(self, elapsed: float) -> GoalResult | None:
        """The outcome while no nav status has arrived at all: undecided for
        :data:`SEEN_WITHIN_S`, then CANCELLED (robot-core never reported the goal)."""
        if self.seen or elapsed <= SEEN_WITHIN_S:
            return None
        return GoalResult(
            GoalOutcome.CANCELLED,
            "robot-core never reported the goal (no nav status)",
            None,
            elapsed,
        )

    def verdict(self, nav: NavStatus, x_m: float, y_m: float, elapsed: float) -> GoalResult | None:
        """The outcome given the nav status and the estimated pose, None while undecided."""
        goal = nav.goal_xy_m
        ours = goal is not None and math.dist(goal, self.xy_m) <= 1e-6
        if not self.seen:
            if not ours:  # robot-core's status from before the goal (it publishes at 2 Hz)
                if elapsed <= SEEN_WITHIN_S:
                    return None
                text = f"robot-core never reported the goal ({nav.status})"
                return GoalResult(GoalOutcome.CANCELLED, text, nav, elapsed)
            self.seen = True
        if not ours:
            text = "goal cancelled" if goal is None else f"goal replaced by {tuple(goal)}"
            return GoalResult(GoalOutcome.CANCELLED, text, nav, elapsed)
        if nav.status == NO_PATH:
            return GoalResult(GoalOutcome.NO_PATH, nav.detail or "no path", nav, elapsed)
        if nav.status == REACHED:
            off_m = math.dist((x_m, y_m), self.xy_m)
            if off_m <= self.tolerance_m:
                return GoalResult(GoalOutcome.REACHED, f"{off_m:.2f} m from the goal", nav, elapsed)
        return None


def _nav_if_any(base: str) -> Plan[NavStatus | None]:
    """The nav status, None while the server has received none (its 503 "no nav yet")."""
    try:
        return (yield from plans.nav(base))
    except ServerError as exc:
        if exc.status == 503 and "no nav" in exc.detail:
            return None
        raise


def wait_goal(
    base: str, tracker: GoalTracker, timeout_s: float, poll_s: float, wall_factor: float
) -> Plan[GoalResult]:
    """Until robot-core reports the goal reached (and the estimated pose is within the
    tolerance of it), no path, or the goal gone; TIMED_OUT after ``timeout_s`` robot seconds
    (or ``wall_factor × timeout_s`` wall seconds)."""
    wall_deadline = time.monotonic() + wall_factor * timeout_s
    while True:
        state = yield from plans.state(base)
        elapsed = state.stamp_s - tracker.accepted_robot_s
        nav = yield from _nav_if_any(base)
        if nav is None:  # the server has no nav status yet (a robot-core just started)
            result = tracker.no_status(elapsed)
        else:
            result = tracker.verdict(nav, state.pose_odom.x_m, state.pose_odom.y_m, elapsed)
        if result is not None:
            return result
        if elapsed > timeout_s or time.monotonic() > wall_deadline:
            where = "no nav status" if nav is None else nav.status
            if nav is not None and nav.detail:
                where = f"{nav.status}: {nav.detail}"
            return GoalResult(
                GoalOutcome.TIMED_OUT,
                f"goal {tracker.xy_m} not reached after {elapsed:.1f} s robot time ({where})",
                nav,
                elapsed,
            )
        yield Sleep(poll_s)


def cancel_goal(base: str) -> Plan[None]:
    yield from call("DELETE", f"{base}/goal")


class GoalHandle:
    """Returned by :meth:`Robot.goal` once robot-core accepted the goal."""

    def __init__(
        self, robot: Robot, x_m: float, y_m: float, tolerance_m: float, accepted_robot_s: float
    ):
        self.robot = robot
        self.tracker = GoalTracker((x_m, y_m), tolerance_m, accepted_robot_s)

    @property
    def xy_m(self) -> tuple[float, float]:
        return self.tracker.xy_m

    def cancel(self) -> None:
        self.robot.cancel_goal()

    def wait(
        self, timeout_s: float, poll_s: float = 0.25, wall_factor: float = WALL_FACTOR
    ) -> GoalResult:
        """Until robot-core reports the goal reached (and the estimated pose is within
        ``tolerance_m`` of it), no path, or the goal gone (cancelled or replaced).

        ``timeout_s`` counts on the robot's clock (its states' stamps), which a loaded machine's
        simulator runs slower than the wall clock; the wall clock is capped at
        ``wall_factor × timeout_s``. Never raises on a timeout: the outcome says TIMED_OUT."""
        plan = wait_goal(self.robot.base, self.tracker, timeout_s, poll_s, wall_factor)
        return self.robot.transport.run(plan)
