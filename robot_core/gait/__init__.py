"""Leg operation (thesis 3.7): gait patterns, the leg queue, swing trajectories."""

from robot_core.gait.engine import (
    GaitRequest,
    GaitState,
    clamp_twist,
    gait_step,
    initial_state,
    move_with_body,
    touchdown_targets,
)
from robot_core.gait.params import GaitParams
from robot_core.gait.pattern import PATTERNS, RIPPLE, TRIPOD, WAVE, GaitPattern
from robot_core.twist import ZERO_TWIST, Twist

__all__ = [
    "PATTERNS",
    "RIPPLE",
    "TRIPOD",
    "WAVE",
    "ZERO_TWIST",
    "GaitParams",
    "GaitPattern",
    "GaitRequest",
    "GaitState",
    "Twist",
    "clamp_twist",
    "gait_step",
    "initial_state",
    "move_with_body",
    "touchdown_targets",
]
