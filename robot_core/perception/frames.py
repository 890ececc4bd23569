"""Rigid transforms and the robot's pose, as perception and mapping use them.

A :class:`RigidTransform` ``T_a_b`` maps points given in frame ``b`` into frame ``a``:
``p_a = R_a_b @ p_b + t_a_b``. Frames (``docs/perception.md``): world x forward at start,
y left, z up; body x forward, y left, z up; camera optical x right, y down, z forward.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.rotations import quaternion_to_rpy, rotation_rpy

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RigidTransform:
    """``T_a_b``: rotation ``R`` (3, 3) and translation ``t`` (3,) in metres."""

    R: FloatArray
    t: FloatArray

    @staticmethod
    def from_xyz_rpy(
        xyz_m: tuple[float, float, float], rpy_rad: tuple[float, float, float]
    ) -> RigidTransform:
        """Translation plus R = Rz(yaw)·Ry(pitch)·Rx(roll)."""
        return RigidTransform(rotation_rpy(*rpy_rad), np.asarray(xyz_m, dtype=np.float64))

    @staticmethod
    def identity() -> RigidTransform:
        return RigidTransform(np.eye(3), np.zeros(3))

    def __matmul__(self, other: RigidTransform) -> RigidTransform:
        """``T_a_b @ T_b_c = T_a_c``."""
        return RigidTransform(self.R @ other.R, self.R @ other.t + self.t)

    def inverse(self) -> RigidTransform:
        return RigidTransform(self.R.T, -(self.R.T @ self.t))

    def apply(self, points: FloatArray) -> FloatArray:
        """Points (N, 3) in frame b → frame a."""
        return np.asarray(points @ self.R.T + self.t)


@dataclass(frozen=True)
class BodyPose:
    """The body's pose in the world frame as mapping uses it.

    ``x_m, y_m, yaw_rad`` come from odometry (or ground truth), ``roll_rad, pitch_rad`` from
    robot-core's attitude estimate, ``z_m`` is the body height above the floor (the stance
    height by default).
    """

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0
    z_m: float = 0.09
    roll_rad: float = 0.0
    pitch_rad: float = 0.0

    @staticmethod
    def from_attitude(
        x_m: float,
        y_m: float,
        yaw_rad: float,
        attitude_xyzw: tuple[float, float, float, float],
        body_height_m: float,
    ) -> BodyPose:
        """Planar pose from odometry, roll and pitch from an attitude estimate (its yaw
        ignored: the planar yaw is odometry's)."""
        roll, pitch, _ = quaternion_to_rpy(attitude_xyzw)
        return BodyPose(x_m, y_m, yaw_rad, body_height_m, roll, pitch)

    def T_level_body(self) -> RigidTransform:
        """Body → level frame: world axes, origin on the floor under the body (x, y, 0)."""
        return RigidTransform.from_xyz_rpy(
            (0.0, 0.0, self.z_m), (self.roll_rad, self.pitch_rad, self.yaw_rad)
        )

    def T_world_level(self) -> RigidTransform:
        return RigidTransform(np.eye(3), np.array([self.x_m, self.y_m, 0.0]))

    def T_world_body(self) -> RigidTransform:
        return self.T_world_level() @ self.T_level_body()
