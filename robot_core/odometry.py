"""Internal velocity positioning (thesis 3.9): the body's motion from the commanded feet.

The thesis assumed no uncertainty in actuation: the stance feet stay put on the ground, so the
body moved by exactly the rigid motion that carries the stance feet's old body-frame positions
onto their new ones. We recover that motion with a 2-D least-squares rigid fit (Kabsch) over
the feet that were on the ground during the tick, and integrate it in the world frame.

The heading can come from the same fit (``feet``) or from the IMU's gyro (``gyro``, the
default: the bias-corrected rate of :mod:`robot_core.estimation.attitude` projected on the
world vertical): feet slip most when turning in place, and a 2° heading error puts a wall 2 m away
7 cm off in the map, while a gyro integrates the turn to a fraction of that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Pose2:
    """Planar pose of the body in the world frame (x forward at start, y left, yaw CCW)."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0


def body_motion_from_feet(
    feet_before: FloatArray, feet_after: FloatArray, stance: BoolArray
) -> tuple[float, float, float]:
    """Body displacement (dx, dy in the old body frame, dyaw) that explains the stance feet.

    Stance feet are world-fixed, so ``after = R(-dyaw) (before - d)``. Needs two stance feet;
    with fewer it reports no motion.
    """
    if int(np.count_nonzero(stance)) < 2:
        return 0.0, 0.0, 0.0
    a = feet_before[stance, :2]
    b = feet_after[stance, :2]
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    h = (a - ca).T @ (b - cb)
    # Rotation R_ab with b ≈ R_ab a + t: angle from the cross-covariance.
    angle = math.atan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])
    dyaw = -angle
    c, s = math.cos(dyaw), math.sin(dyaw)
    # before = d + R(dyaw) after  →  d = mean(before) − R(dyaw) mean(after)
    dx = ca[0] - (c * cb[0] - s * cb[1])
    dy = ca[1] - (s * cb[0] + c * cb[1])
    return float(dx), float(dy), float(dyaw)


def integrate(pose: Pose2, dx: float, dy: float, dyaw: float) -> Pose2:
    """Pose after moving (dx, dy) in the body frame and turning dyaw."""
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    yaw = math.atan2(math.sin(pose.yaw_rad + dyaw), math.cos(pose.yaw_rad + dyaw))
    return Pose2(pose.x_m + c * dx - s * dy, pose.y_m + s * dx + c * dy, yaw)
