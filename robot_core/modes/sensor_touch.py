"""Mode 3 (L4), sensor touch (thesis 3.15, Figs. 3.18–3.19), for every foot and direction.

Driven by teleop like mode 1, but every swing feels for the ground with the foot sensors
(the gait's moving states 0–3). When a leg finds no ground and has come back to where it
lifted off, the robot backs off at full speed, opposite to the way it was walking, for a
few ticks, then stops — and stays stopped until a mode button is pressed.
"""

from __future__ import annotations

import math
from enum import Enum

from robot_core.config import GaitConfig
from robot_core.messages import Mode
from robot_core.model import LEG_NAMES
from robot_core.modes.behaviours import ModeInputs, ModeOutput
from robot_core.twist import ZERO_TWIST, Twist


class TouchPhase(Enum):
    SENSING = "sensing"
    BACKING_OFF = "backing off"
    STOPPED = "stopped"


class SensorTouch:
    available = True
    reason = ""

    def __init__(self, gait: GaitConfig, backoff_s: float = 0.5) -> None:
        self.gait = gait
        self.backoff_ticks = max(1, round(backoff_s * gait.rate_hz))
        self.reset()

    def reset(self, handed_over_from: Mode | None = None) -> None:
        self.phase = TouchPhase.SENSING
        self.last_motion = ZERO_TWIST
        self.backoff = ZERO_TWIST
        self.ticks_left = 0
        self.edge_leg: int | None = None

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if self.phase is TouchPhase.SENSING:
            if inputs.no_ground:
                return self._start_backoff(inputs.no_ground[0])
            twist = inputs.teleop or ZERO_TWIST
            if not inputs.executed.is_zero():
                self.last_motion = inputs.executed
            if not twist.is_zero():
                self.last_motion = twist
            status = "walking, feeling for the ground" if not twist.is_zero() else "standing"
            return ModeOutput(twist, status, sense_ground=True)
        if self.phase is TouchPhase.BACKING_OFF:
            self.ticks_left -= 1
            if self.ticks_left <= 0:
                self.phase = TouchPhase.STOPPED
            else:
                return ModeOutput(self.backoff, f"no ground under {self._leg()}: backing off")
        return ModeOutput(
            ZERO_TWIST,
            f"stopped: no ground under {self._leg()} — press a mode button",
            immediate=True,
        )

    def _start_backoff(self, leg: int) -> ModeOutput:
        self.edge_leg = leg
        self.phase = TouchPhase.BACKING_OFF
        self.ticks_left = self.backoff_ticks
        self.backoff = backoff_twist(self.last_motion, self.gait)
        text = f"no ground under {self._leg()}: backing off"
        return ModeOutput(self.backoff, text, events=(("no_ground", text),))

    def _leg(self) -> str:
        return LEG_NAMES[self.edge_leg] if self.edge_leg is not None else "a foot"


def backoff_twist(motion: Twist, gait: GaitConfig) -> Twist:
    """Full speed opposite to ``motion`` (its translation; a pure turn turns back)."""
    fx, fy = motion.forward_m_s, motion.sideways_m_s
    norm = math.hypot(fx / gait.max_forward_m_s, fy / gait.max_sideways_m_s)
    if norm > 1e-6:
        # Unit normalised magnitude: full speed, within every axis limit.
        return Twist(-fx / norm, -fy / norm, 0.0)
    if abs(motion.yaw_rate_rad_s) > 1e-6:
        return Twist(0.0, 0.0, -math.copysign(gait.max_yaw_rate_rad_s, motion.yaw_rate_rad_s))
    return Twist(-gait.max_forward_m_s, 0.0, 0.0)
