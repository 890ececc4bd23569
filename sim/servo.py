"""AX-12A position resolution and deadband, applied between robot-core and PyBullet's motors.

The AX-12A's goal and present position are integers: 1024 ticks over 300° (0.293°/tick),
tick 512 at the joint's zero. A goal within the compliance margin of the servo's current goal
does not move it (``servo_deadband_ticks``, the AX-12A compliance margin — a servo resting
inside its margin does not push). Readback is the present position rounded to a tick, and the
present speed rounded to the AX-12A's speed unit (0.111 rpm).

``ServoModel(None)`` (ideal sensors) passes targets and readings through unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from robot_core.config import SensorNoiseConfig
from robot_core.hardware.interface import FloatArray

SPEED_UNIT_RAD_S = 0.111 * 2.0 * math.pi / 60.0
"""AX-12A present-speed resolution: 0.111 rpm per unit (rad/s)."""


def quantise(values: FloatArray, step: float) -> FloatArray:
    """``values`` rounded to the nearest multiple of ``step``."""
    return np.asarray(np.rint(values / step) * step)


class ServoModel:
    """The goal each servo actually holds, and what its position register reads."""

    def __init__(self, config: SensorNoiseConfig | None) -> None:
        self.config = config
        self._goal_ticks: FloatArray | None = None

    def reset(self, q_rad: FloatArray) -> FloatArray:
        """Start holding ``q_rad`` (rounded to ticks); the goal the motors get."""
        if self.config is None:
            return q_rad
        self._goal_ticks = np.rint(q_rad / self.config.servo_tick_rad)
        return np.asarray(self._goal_ticks * self.config.servo_tick_rad)

    def goal(self, q_rad: FloatArray) -> FloatArray:
        """The goal the servos hold after robot-core commands ``q_rad``."""
        cfg = self.config
        if cfg is None:
            return q_rad
        ticks = np.rint(q_rad / cfg.servo_tick_rad)
        if self._goal_ticks is None:
            self._goal_ticks = ticks
        else:
            moved = np.abs(ticks - self._goal_ticks) > cfg.servo_deadband_ticks
            self._goal_ticks = np.where(moved, ticks, self._goal_ticks)
        return np.asarray(self._goal_ticks * cfg.servo_tick_rad)

    def read(self, q_rad: FloatArray, dq_rad_s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """What the present position and speed registers report."""
        cfg = self.config
        if cfg is None:
            return q_rad, dq_rad_s
        return quantise(q_rad, cfg.servo_tick_rad), quantise(dq_rad_s, SPEED_UNIT_RAD_S)
