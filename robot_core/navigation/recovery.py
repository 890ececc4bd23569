"""Recovery before giving up (Nav2's recovery behaviours, in sequence): turn in place to look,
back off a step, then replan.

The camera sees 58°, so a full turn in place shows the map everything around the robot: the
rays of those frames clear cells that were stale (an obstacle since removed, a false hit), and
fill in the unseen space the plan failed in. Backing off a step moves the robot out of a spot
where the inflation boxed it in, so it is done only when the robot stands on a blocked cell
(elsewhere a step back only moves a robot that has nowhere to go). :class:`Recovery` is a pure
state machine driven by time and pose; it owns no clock and no I/O, and says which step it is
in (for the console's events).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from robot_core.config import NavRecoveryConfig
from robot_core.odometry import Pose2


class RecoveryStep(Enum):
    TURN = "turn in place to look"
    BACK_OFF = "back off a step"
    REPLAN = "replan"


@dataclass(frozen=True)
class RecoveryOutput:
    forward_m_s: float
    yaw_rate_rad_s: float
    step: RecoveryStep


class Recovery:
    def __init__(self, config: NavRecoveryConfig | None = None) -> None:
        self.config = config or NavRecoveryConfig()
        self.step_now: RecoveryStep | None = None
        self._turned = 0.0
        self._last_yaw = 0.0
        self._from_xy = (0.0, 0.0)
        self._back_off = True

    @property
    def active(self) -> bool:
        return self.step_now is not None and self.step_now is not RecoveryStep.REPLAN

    def start(self, pose: Pose2, back_off: bool = True) -> RecoveryStep:
        """Begin a recovery; ``back_off``: whether the step back follows the turn (the robot
        stands where the inflation blocks it)."""
        self.step_now = RecoveryStep.TURN
        self._back_off = back_off
        self._turned = 0.0
        self._last_yaw = pose.yaw_rad
        return self.step_now

    def start_back_off(self, pose: Pose2) -> RecoveryStep:
        """Straight to backing off (a bump: looking around first would push on the obstacle)."""
        self.step_now = RecoveryStep.BACK_OFF
        self._from_xy = (pose.x_m, pose.y_m)
        return self.step_now

    def stop(self) -> None:
        self.step_now = None

    def step(self, pose: Pose2) -> RecoveryOutput:
        """The command for this tick; ``step`` is REPLAN once the motions are done."""
        cfg = self.config
        if self.step_now is RecoveryStep.TURN:
            d = math.remainder(pose.yaw_rad - self._last_yaw, 2.0 * math.pi)
            self._turned += abs(d)
            self._last_yaw = pose.yaw_rad
            if self._turned < cfg.turn_angle_rad:
                return RecoveryOutput(0.0, cfg.turn_rate_rad_s, RecoveryStep.TURN)
            self.step_now = RecoveryStep.BACK_OFF if self._back_off else RecoveryStep.REPLAN
            self._from_xy = (pose.x_m, pose.y_m)
        if self.step_now is RecoveryStep.BACK_OFF:
            if math.dist((pose.x_m, pose.y_m), self._from_xy) < cfg.back_off_m:
                return RecoveryOutput(-cfg.back_off_speed_m_s, 0.0, RecoveryStep.BACK_OFF)
            self.step_now = RecoveryStep.REPLAN
        return RecoveryOutput(0.0, 0.0, RecoveryStep.REPLAN)
