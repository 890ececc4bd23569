"""Path following: the thesis 3.13 follower and the rotation-command filter (pure, no time)."""

from robot_core.control.follower import (
    FollowerConfig,
    FollowerOutput,
    FollowerStatus,
    PathFollower,
    wrap_angle,
)
from robot_core.control.rotation_filter import RotationFilter, RotationFilterConfig

__all__ = [
    "FollowerConfig",
    "FollowerOutput",
    "FollowerStatus",
    "PathFollower",
    "RotationFilter",
    "RotationFilterConfig",
    "wrap_angle",
]
