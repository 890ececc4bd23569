"""Mode 6 (R1), balancing: IMU roll and pitch fed back through body IK to keep the body level.

The body attitude in the world is the ground's tilt plus the body's posture over its feet;
the controller turns the posture against the measured tilt (integral action, so a constant
slope is cancelled exactly), rate-limited so the servos never get a jump. Teleop still drives
(walking while balancing). A rate term is available but off: with the servos' lag and one
tick of delay, 0.125 s of gyro feedback made the body oscillate (measured on the platform).
"""

from __future__ import annotations

import math

from robot_core.config import BalanceConfig
from robot_core.kinematics import BodyPosture
from robot_core.messages import Mode
from robot_core.modes.behaviours import ModeInputs, ModeOutput
from robot_core.twist import ZERO_TWIST


class Balancing:
    available = True
    reason = ""

    def __init__(self, config: BalanceConfig | None = None) -> None:
        self.config = config or BalanceConfig()
        self.reset()

    def reset(self, handed_over_from: Mode | None = None) -> None:
        self.posture = BodyPosture()

    def step(self, inputs: ModeInputs) -> ModeOutput:
        roll = self._next(self.posture.roll_rad, inputs.roll_rad, inputs.roll_rate_rad_s)
        pitch = self._next(self.posture.pitch_rad, inputs.pitch_rad, inputs.pitch_rate_rad_s)
        self.posture = BodyPosture(roll, pitch, 0.0)
        twist = inputs.teleop or ZERO_TWIST
        tilt = math.degrees(math.hypot(inputs.roll_rad, inputs.pitch_rad))
        status = f"balancing (tilt {tilt:.1f}°)" + (", walking" if not twist.is_zero() else "")
        return ModeOutput(twist, status, posture=self.posture)

    def _next(self, posture: float, tilt: float, rate: float) -> float:
        c = self.config
        step = -(c.gain_per_tick * tilt + c.rate_gain_s * c.gain_per_tick * rate)
        step = max(-c.max_step_rad, min(c.max_step_rad, step))
        return max(-c.max_posture_rad, min(c.max_posture_rad, posture + step))
