"""Frame transforms of the robot for the recording: pure functions of a state and the config.

Frames (``docs/conventions.md``; the leg links are the URDF's, ``sim.model``):
``world`` → ``odom`` (identity: the map is centred on the start) → ``body`` (robot-core's
odometry pose, roll and pitch from the IMU, z the stance body height) → per leg
``<LEG>_coxa`` → ``<LEG>_femur`` → ``<LEG>_tibia`` → ``<LEG>_foot``, and ``body`` →
``camera_optical``. Joint conventions are those of :mod:`robot_core.kinematics.leg`: the coxa
turns about +z of the mount, femur and tibia about −y of their parent link.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from hexapod.recording.topics import CAMERA_FRAME, ODOM_FRAME, WORLD_FRAME
from hexapod.sim.model import BODY_LINK, link_names
from robot_core.config import RobotConfig
from robot_core.model import LEG_NAMES, N_JOINTS
from robot_core.perception.camera_model import CameraConfig

Quat = tuple[float, float, float, float]
Vec = tuple[float, float, float]


@dataclass(frozen=True)
class Transform:
    """``child`` in ``parent``: translation (m) and rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation_m: Vec
    rotation_xyzw: Quat


def quat_from_rpy(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Quat:
    """Quaternion (x, y, z, w) of R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cy, sy = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def quat_from_matrix(r: np.ndarray) -> Quat:
    """Quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    m = np.asarray(r, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def _about_z(angle_rad: float) -> Quat:
    return (0.0, 0.0, math.sin(angle_rad / 2), math.cos(angle_rad / 2))


def _about_minus_y(angle_rad: float) -> Quat:
    return (0.0, -math.sin(angle_rad / 2), 0.0, math.cos(angle_rad / 2))


def link_frames() -> tuple[str, ...]:
    """Every robot link frame the transforms name: the body and 4 links per leg."""
    return (BODY_LINK, *(name for leg in LEG_NAMES for name in link_names(leg)))


def leg_transforms(config: RobotConfig, joint_positions_rad: tuple[float, ...]) -> list[Transform]:
    """body → coxa → femur → tibia → foot of every leg, for 18 joint angles."""
    if len(joint_positions_rad) != N_JOINTS:
        raise ValueError(f"need {N_JOINTS} joint angles, got {len(joint_positions_rad)}")
    leg, body = config.leg, config.body
    out: list[Transform] = []
    for i, name in enumerate(LEG_NAMES):
        q0, q1, q2 = joint_positions_rad[3 * i : 3 * i + 3]
        coxa, femur, tibia, foot = link_names(name)
        mx, my = body.mount_xy_m[i]
        out += [
            Transform(BODY_LINK, coxa, (mx, my, 0.0), _about_z(body.mount_yaw_rad[i] + q0)),
            Transform(coxa, femur, (leg.coxa_m, 0.0, 0.0), _about_minus_y(q1)),
            Transform(femur, tibia, (leg.femur_m, 0.0, 0.0), _about_minus_y(q2)),
            Transform(tibia, foot, (0.0, 0.0, -leg.tibia_m), (0.0, 0.0, 0.0, 1.0)),
        ]
    return out


@functools.cache
def camera_transform(camera: CameraConfig) -> Transform:
    """body → the camera's optical frame (z along the view, x right, y down)."""
    T = camera.T_body_camera()
    t = (float(T.t[0]), float(T.t[1]), float(T.t[2]))
    return Transform(BODY_LINK, CAMERA_FRAME, t, quat_from_matrix(T.R))


def body_transform(
    x_m: float, y_m: float, yaw_rad: float, roll_rad: float, pitch_rad: float, z_m: float
) -> Transform:
    """odom → body: robot-core's belief (odometry x, y, yaw; IMU roll, pitch)."""
    return Transform(
        ODOM_FRAME, BODY_LINK, (x_m, y_m, z_m), quat_from_rpy(roll_rad, pitch_rad, yaw_rad)
    )


WORLD_ODOM = Transform(WORLD_FRAME, ODOM_FRAME, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
