"""State estimation robot-core does itself from raw sensors (attitude from gyro + accelerometer)."""

from robot_core.estimation.attitude import (
    LEVEL,
    AttitudeConfig,
    AttitudeEstimate,
    AttitudeFilter,
    attitude_step,
    quaternion_from_gravity,
)

__all__ = [
    "LEVEL",
    "AttitudeConfig",
    "AttitudeEstimate",
    "AttitudeFilter",
    "attitude_step",
    "quaternion_from_gravity",
]
