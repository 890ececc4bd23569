"""Recovery by itself (issue 15): notice a fallen or a stuck simulated robot.

:class:`RecoveryMonitor` is pure (no time, no I/O): fed every tick's :class:`RobotState`, it
answers a :class:`Recovery` when the robot

- has **fallen**: the *true* body tilt (the simulator's ground truth) beyond
  ``safety.fallen_tilt_rad`` (45°) for ``recovery.fallen_hold_s``; or
- is **stuck**: walking (a non-zero gait command) for ``recovery.stuck_s`` (30 s, stops
  excluded) while its true position moved less than ``recovery.progress_m`` and its heading
  turned less than ``recovery.progress_rad``.

It reads ground truth the way a booth attendant looks at the robot, so it only ever acts in
the simulator: a state without ``pose_truth`` (a real robot) is never judged, and robot-core
refuses a reset on real hardware anyway. While the e-stop is latched it does nothing (a
respawn would release it: a human's decision). The bus node turns a verdict into a
:class:`~robot_core.messages.ResetCommand` (:func:`robot_core.bus.node.with_recovery`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from robot_core.config import RecoveryConfig
from robot_core.messages import RobotState
from robot_core.rotations import tilt_rad

__all__ = ["Recovery", "RecoveryMonitor", "Trouble"]

MOVING_EPS = 1e-3
"""A gait command component above this (m/s, rad/s) counts as walking."""


class Trouble(Enum):
    FALLEN = "fallen"
    STUCK = "stuck"


@dataclass(frozen=True)
class Recovery:
    trouble: Trouble
    detail: str


def _moving(state: RobotState) -> bool:
    c = state.command
    return max(abs(c.forward_m_s), abs(c.sideways_m_s), abs(c.yaw_rate_rad_s)) > MOVING_EPS


def _angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class RecoveryMonitor:
    def __init__(self, config: RecoveryConfig, fallen_tilt_rad: float) -> None:
        self.config = config
        self.fallen_tilt_rad = fallen_tilt_rad
        self.reset()

    def reset(self) -> None:
        """Forget everything (a respawn, or sim time going backwards)."""
        self._last_s: float | None = None
        self._tilted_since_s: float | None = None
        self._anchor: tuple[float, float, float] | None = None
        self._walked_s = 0.0
        self._quiet_until_s = -math.inf

    def update(self, state: RobotState) -> Recovery | None:
        truth = state.pose_truth
        now = state.stamp_s
        if self._last_s is not None and now < self._last_s:
            self.reset()  # the sim was reset: its clock starts again
        dt = 0.0 if self._last_s is None else now - self._last_s
        self._last_s = now
        if truth is None or state.estop or now < self._quiet_until_s:
            self._tilted_since_s = None
            self._anchor = None
            self._walked_s = 0.0
            return None
        found = self._fallen(now, truth.roll_rad, truth.pitch_rad) or self._stuck(
            state, dt, (truth.x_m, truth.y_m, truth.yaw_rad)
        )
        if found is not None:
            self._quiet_until_s = now + self.config.cooldown_s
            self._tilted_since_s = None
            self._anchor = None
            self._walked_s = 0.0
        return found

    def _fallen(self, now: float, roll: float, pitch: float) -> Recovery | None:
        tilt = float(tilt_rad(roll, pitch))
        if tilt <= self.fallen_tilt_rad:
            self._tilted_since_s = None
            return None
        if self._tilted_since_s is None:
            self._tilted_since_s = now
        if now - self._tilted_since_s < self.config.fallen_hold_s:
            return None
        return Recovery(
            Trouble.FALLEN,
            f"fallen: true tilt {math.degrees(tilt):.0f}° > "
            f"{math.degrees(self.fallen_tilt_rad):.0f}° for {self.config.fallen_hold_s:g} s",
        )

    def _stuck(
        self, state: RobotState, dt: float, pose: tuple[float, float, float]
    ) -> Recovery | None:
        if self._anchor is None:
            self._anchor, self._walked_s = pose, 0.0
        ax, ay, ayaw = self._anchor
        moved_m = math.hypot(pose[0] - ax, pose[1] - ay)
        turned = abs(_angle(pose[2] - ayaw))
        if moved_m >= self.config.progress_m or turned >= self.config.progress_rad:
            self._anchor, self._walked_s = pose, 0.0
            return None
        if _moving(state):
            self._walked_s += dt
        if self._walked_s < self.config.stuck_s:
            return None
        return Recovery(
            Trouble.STUCK,
            f"stuck: walked {self._walked_s:.0f} s but moved {100 * moved_m:.0f} cm "
            f"(< {100 * self.config.progress_m:.0f} cm)",
        )
