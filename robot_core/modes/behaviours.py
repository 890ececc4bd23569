"""What each mode does with its inputs: a body twist request, a posture, a status line.

A behaviour is a small object with ``available`` / ``reason`` (can it run on this robot, and
if not, why), ``reset()`` (called when its button is pressed) and ``step(inputs) ->
ModeOutput``. A mode this build cannot run is :class:`NotAvailable`: it holds the robot
still and says so in the state; it never fakes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

from robot_core.config import CorridorConfig
from robot_core.kinematics import NEUTRAL_POSTURE, BodyPosture
from robot_core.messages import Mode
from robot_core.modes.clearance import ClearFor, release_corridor
from robot_core.odometry import Pose2
from robot_core.twist import ZERO_TWIST, Twist


class WorldView(Protocol):
    """What modes may ask of robot-core's world model (read only)."""

    @property
    def version(self) -> int:
        """Bumped on every map update."""
        ...

    def planning_map(self) -> npt.NDArray[np.uint8]: ...

    def obstacle_ahead(self, pose: Pose2, corridor: CorridorConfig) -> bool: ...


@dataclass(frozen=True)
class ModeInputs:
    """What robot-core knows at the start of a tick, for the active mode to act on."""

    now_s: float
    teleop: Twist | None
    """The fresh teleop request, or None when there is none (or it went stale)."""
    contacts: tuple[bool, ...] = (True,) * 6
    """Sensed ground contact per foot (FSR voltage over the threshold)."""
    no_ground: tuple[int, ...] = ()
    """Legs whose swing found no ground in the last tick (mode 3's gait reports it)."""
    executed: Twist = ZERO_TWIST
    """The twist the gait executed in the last tick."""
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    """Body attitude from the IMU."""
    roll_rate_rad_s: float = 0.0
    pitch_rate_rad_s: float = 0.0
    pose: Pose2 = field(default_factory=Pose2)
    """The robot's planar pose (odometry)."""
    world: WorldView | None = None
    """The world model, when the robot has a depth camera."""


@dataclass(frozen=True)
class ModeOutput:
    twist: Twist
    status: str
    immediate: bool = False
    """Stop at once rather than ramp (only meaningful with a zero twist)."""
    sense_ground: bool = False
    """Let the gait feel for the ground with the foot sensors (mode 3)."""
    posture: BodyPosture = NEUTRAL_POSTURE
    switch_to: Mode | None = None
    """Hand over to another mode (mode 2 ⇄ mode 4)."""
    events: tuple[tuple[str, str], ...] = field(default=())
    """(kind, text) events to publish."""


class ModeBehaviour(Protocol):
    @property
    def available(self) -> bool: ...

    @property
    def reason(self) -> str:
        """Why the mode is not available (empty when it is)."""
        ...

    def reset(self, handed_over_from: Mode | None = None) -> None:
        """Start afresh: its button was pressed, or another mode handed over to it."""
        ...

    def step(self, inputs: ModeInputs) -> ModeOutput: ...


class TeleopWalk:
    """Mode 1 (L6): normal walking, driven by teleop."""

    available = True
    reason = ""

    def reset(self, handed_over_from: Mode | None = None) -> None:
        pass

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if inputs.teleop is None:
            return ModeOutput(ZERO_TWIST, "standing: waiting for teleop")
        if inputs.teleop.is_zero():
            return ModeOutput(ZERO_TWIST, "standing")
        return ModeOutput(inputs.teleop, "walking")


class ObstacleStop:
    """Mode 4 (R3): stop and stand. Mode 2 hands over here when it sees an obstacle and takes
    back once the way is clear with hysteresis (:mod:`robot_core.modes.clearance`): the
    corridor plus ``clear_margin_m`` clear for ``clear_hold_s``. Pressed by hand, it just stops."""

    available = True
    reason = ""

    def reset(self, handed_over_from: Mode | None = None) -> None:
        self.from_mode_2 = handed_over_from is Mode.OBSTACLE_CHECK
        self.clear_for.reset()

    def __init__(
        self,
        corridor: CorridorConfig | None = None,
        clear_margin_m: float = 0.0,
        clear_hold_s: float = 0.0,
    ) -> None:
        self.corridor = corridor or CorridorConfig()
        self.release = release_corridor(self.corridor, clear_margin_m)
        self.clear_for = ClearFor(clear_hold_s)
        self.from_mode_2 = False

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if not self.from_mode_2:
            return ModeOutput(ZERO_TWIST, "stopped (obstacle stop)")
        clear = inputs.world is not None and not inputs.world.obstacle_ahead(
            inputs.pose, self.release
        )
        if self.clear_for.update(inputs.now_s, clear):
            self.from_mode_2 = False
            text = (
                f"way clear beyond {self.release.distance_m:.2f} m for "
                f"{self.clear_for.hold_s:.1f} s: back to mode 2"
            )
            return ModeOutput(
                ZERO_TWIST, text, switch_to=Mode.OBSTACLE_CHECK, events=(("clear", text),)
            )
        if clear:
            return ModeOutput(ZERO_TWIST, "stopped: way clearing, waiting", immediate=True)
        return ModeOutput(ZERO_TWIST, "stopped: obstacle ahead", immediate=True)


@dataclass
class NotAvailable:
    """A mode this build cannot run: it holds still and its state says why."""

    reason: str
    available: bool = False

    def reset(self, handed_over_from: Mode | None = None) -> None:
        pass

    def step(self, inputs: ModeInputs) -> ModeOutput:
        return ModeOutput(ZERO_TWIST, f"not available yet: {self.reason}", immediate=True)
