"""Rotations, written once: roll-pitch-yaw ``R = Rz(yaw) · Ry(pitch) · Rx(roll)`` and
quaternions ``(x, y, z, w)`` (PyBullet's order), as ``docs/conventions.md`` states them."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def rotation_rpy(roll: float, pitch: float, yaw: float) -> FloatArray:
    """R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quaternion_to_rpy(q_xyzw: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad) of a unit quaternion (x, y, z, w), R = Rz·Ry·Rx."""
    x, y, z, w = q_xyzw
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def tilt_rad(roll_rad: npt.ArrayLike, pitch_rad: npt.ArrayLike) -> FloatArray:
    """Angle between the body's z axis and the world's (rad), from roll and pitch (scalars or
    arrays): the body tilt the scenarios and the state report."""
    if isinstance(roll_rad, float) and isinstance(pitch_rad, float):  # every tick: no ufuncs
        c = math.cos(roll_rad) * math.cos(pitch_rad)
        return np.asarray(math.acos(min(1.0, max(-1.0, c))))
    c = np.cos(np.asarray(roll_rad, dtype=float)) * np.cos(np.asarray(pitch_rad, dtype=float))
    return np.asarray(np.arccos(np.clip(c, -1.0, 1.0)))
