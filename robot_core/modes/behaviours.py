"""What each mode does with its inputs: a body twist request and a status line.

A behaviour is a small object with ``availability`` (can it run on this robot, and if not,
why) and ``step(inputs) -> ModeOutput``. Modes that later work fills in are
:class:`NotAvailable`: they hold the robot still and say so in the state; they never fake.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from robot_core.gait.engine import ZERO_TWIST, Twist
from robot_core.messages import Mode


@dataclass(frozen=True)
class ModeInputs:
    now_s: float
    teleop: Twist | None
    """The fresh teleop request, or None when there is none (or it went stale)."""


@dataclass(frozen=True)
class ModeOutput:
    twist: Twist
    status: str
    immediate: bool = False


class ModeBehaviour(Protocol):
    @property
    def available(self) -> bool: ...

    @property
    def reason(self) -> str:
        """Why the mode is not available (empty when it is)."""
        ...

    def step(self, inputs: ModeInputs) -> ModeOutput: ...


class TeleopWalk:
    """Mode 1 (L6): normal walking, driven by teleop."""

    available = True
    reason = ""

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if inputs.teleop is None:
            return ModeOutput(ZERO_TWIST, "standing: waiting for teleop")
        if inputs.teleop.is_zero():
            return ModeOutput(ZERO_TWIST, "standing")
        return ModeOutput(inputs.teleop, "walking")


class ObstacleStop:
    """Mode 4 (R3): stop and stand. Mode 2 switches here when it sees an obstacle."""

    available = True
    reason = ""

    def step(self, inputs: ModeInputs) -> ModeOutput:
        return ModeOutput(ZERO_TWIST, "stopped (obstacle stop)")


@dataclass(frozen=True)
class NotAvailable:
    """A mode this build cannot run yet: it holds still and its state says why."""

    reason: str
    available: bool = False

    def step(self, inputs: ModeInputs) -> ModeOutput:
        return ModeOutput(ZERO_TWIST, f"not available yet: {self.reason}", immediate=True)


def default_behaviours() -> dict[Mode, ModeBehaviour]:
    """The behaviours of the six modes in this build."""
    return {
        Mode.WALK: TeleopWalk(),
        Mode.OBSTACLE_CHECK: NotAvailable("needs the depth camera and obstacle detection"),
        Mode.SENSOR_TOUCH: NotAvailable("needs the foot force sensors"),
        Mode.OBSTACLE_STOP: ObstacleStop(),
        Mode.PLANNING: NotAvailable("needs mapping and the D* Lite planner"),
        Mode.BALANCING: NotAvailable("needs IMU balancing through body IK"),
    }
