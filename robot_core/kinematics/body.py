"""Body kinematics: the six coxa mounts, feet in the body frame, and whole-robot IK/FK.

``p_body_feet`` is a (6, 3) array of foot positions in the body frame (origin at the body
centre in the plane of the coxa joints, x forward, y left, z up). A body posture offset
(roll, pitch, height) rotates and lifts the body over feet that stay where they are; mode 6
(balancing) uses it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.config import BodyGeometry, LegGeometry, RobotConfig, StanceConfig
from robot_core.errors import UnreachableTarget
from robot_core.kinematics.leg import leg_segment_points, legs_fk, legs_ik
from robot_core.model import N_LEGS
from robot_core.rotations import rotation_rpy

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class BodyPosture:
    """Body attitude and height relative to the nominal stance (the feet stay put)."""

    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    dz_m: float = 0.0


NEUTRAL_POSTURE = BodyPosture()


def mount_transforms(body: BodyGeometry) -> tuple[FloatArray, FloatArray]:
    """Per leg: rotation ``R_body_leg`` (6, 3, 3) and origin ``t_body_leg`` (6, 3)."""
    rotations = np.array([rotation_rpy(0.0, 0.0, yaw) for yaw in body.mount_yaw_rad])
    origins = np.array([[x, y, 0.0] for x, y in body.mount_xy_m])
    return rotations, origins


def neutral_feet(body: BodyGeometry, stance: StanceConfig) -> FloatArray:
    """Standing foot positions in the body frame, shape (6, 3)."""
    feet = np.zeros((N_LEGS, 3))
    for i, ((x, y), yaw) in enumerate(zip(body.mount_xy_m, body.mount_yaw_rad, strict=True)):
        feet[i] = (
            x + stance.foot_radius_m * math.cos(yaw),
            y + stance.foot_radius_m * math.sin(yaw),
            -stance.body_height_m,
        )
    return feet


class BodyKinematics:
    """Whole-robot IK/FK for one configuration (precomputes the mount transforms)."""

    def __init__(self, config: RobotConfig) -> None:
        self.leg: LegGeometry = config.leg
        self.body: BodyGeometry = config.body
        self.R_body_leg, self.t_body_leg = mount_transforms(config.body)
        self.neutral_feet: FloatArray = neutral_feet(config.body, config.stance)

    def body_to_leg(self, leg: int, p_body: FloatArray) -> FloatArray:
        """A body-frame point in leg ``leg``'s frame."""
        return np.asarray(self.R_body_leg[leg].T @ (p_body - self.t_body_leg[leg]))

    def leg_to_body(self, leg: int, p_leg: FloatArray) -> FloatArray:
        """A leg-frame point in the body frame."""
        return np.asarray(self.R_body_leg[leg] @ p_leg + self.t_body_leg[leg])

    def ik(self, p_body_feet: FloatArray, posture: BodyPosture = NEUTRAL_POSTURE) -> FloatArray:
        """Joint angles (18,) that put the feet at ``p_body_feet`` under ``posture``.

        Raises :class:`UnreachableTarget` naming the first leg that cannot reach.
        """
        feet = self._apply_posture(p_body_feet, posture)
        p_leg = np.matmul(self.R_body_leg.transpose(0, 2, 1), (feet - self.t_body_leg)[:, :, None])
        try:
            return legs_ik(self.leg, p_leg[:, :, 0]).reshape(3 * N_LEGS)
        except UnreachableTarget as exc:
            raise UnreachableTarget(f"leg {exc.leg}: {exc}", leg=exc.leg) from exc

    def fk(self, q_rad: FloatArray, posture: BodyPosture = NEUTRAL_POSTURE) -> FloatArray:
        """Foot positions (6, 3) in the (posture-free) body frame for joint angles (18,)."""
        p_leg = legs_fk(self.leg, np.asarray(q_rad, dtype=np.float64).reshape(N_LEGS, 3))
        feet = np.matmul(self.R_body_leg, p_leg[:, :, None])[:, :, 0] + self.t_body_leg
        return self._remove_posture(feet, posture)

    def segment_points(self, q_rad: FloatArray) -> FloatArray:
        """Body-frame joint and foot points for drawing, shape (6, 4, 3)."""
        return np.array(
            [
                [
                    self.leg_to_body(leg, p)
                    for p in leg_segment_points(self.leg, q_rad[3 * leg : 3 * leg + 3])
                ]
                for leg in range(N_LEGS)
            ]
        )

    def _posture_transform(self, posture: BodyPosture) -> tuple[FloatArray, FloatArray]:
        R = rotation_rpy(posture.roll_rad, posture.pitch_rad, 0.0)
        return R, np.array([0.0, 0.0, posture.dz_m])

    def _apply_posture(self, feet: FloatArray, posture: BodyPosture) -> FloatArray:
        if posture == NEUTRAL_POSTURE:
            return feet
        # The tilted, lifted body sees world-fixed feet at R^T (p - t).
        R, t = self._posture_transform(posture)
        return np.asarray((feet - t) @ R)

    def _remove_posture(self, feet: FloatArray, posture: BodyPosture) -> FloatArray:
        if posture == NEUTRAL_POSTURE:
            return feet
        R, t = self._posture_transform(posture)
        return np.asarray(feet @ R.T + t)


def standing_joint_angles(config: RobotConfig) -> FloatArray:
    """Joint angles (18,) of the nominal standing pose."""
    kin = BodyKinematics(config)
    return kin.ik(kin.neutral_feet)
