"""Leg operation (thesis 3.7): gait patterns, the leg queue, swing trajectories."""

from robot_core.gait.engine import (
    ZERO_TWIST,
    GaitParams,
    GaitRequest,
    GaitState,
    Twist,
    clamp_twist,
    gait_step,
    initial_state,
    move_with_body,
    touchdown_targets,
)
from robot_core.gait.pattern import PATTERNS, RIPPLE, TRIPOD, WAVE, GaitPattern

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
