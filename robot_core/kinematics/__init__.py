"""Leg and body kinematics: pure functions of the geometry, no time and no I/O."""

from robot_core.kinematics.body import (
    NEUTRAL_POSTURE,
    BodyKinematics,
    BodyPosture,
    neutral_feet,
    standing_joint_angles,
)
from robot_core.kinematics.leg import (
    leg_fk,
    leg_ik,
    leg_segment_points,
    legs_fk,
    legs_ik,
    within_limits,
)
from robot_core.rotations import rotation_rpy

__all__ = [
    "NEUTRAL_POSTURE",
    "BodyKinematics",
    "BodyPosture",
    "leg_fk",
    "leg_ik",
    "leg_segment_points",
    "legs_fk",
    "legs_ik",
    "neutral_feet",
    "rotation_rpy",
    "standing_joint_angles",
    "within_limits",
]
