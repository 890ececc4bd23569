"""The check every backend runs on a joint command before it reaches a motor."""

from __future__ import annotations

import functools

import numpy as np

from robot_core.config import LegGeometry
from robot_core.errors import InvalidCommand, JointLimitViolation
from robot_core.hardware.interface import FloatArray
from robot_core.model import JOINT_NAMES, N_JOINTS

LIMIT_TOLERANCE_RAD = 1e-6
"""Slack on the joint limits so values the IK clipped to a limit pass."""


@functools.lru_cache(maxsize=16)
def joint_limit_arrays(geometry: LegGeometry) -> tuple[FloatArray, FloatArray]:
    """Lower and upper limits (rad) of the 18 joints in joint order (read-only arrays, built
    once per geometry: every command of every tick is checked against them)."""
    lo = np.array([geometry.limits_rad[j % 3][0] for j in range(N_JOINTS)])
    hi = np.array([geometry.limits_rad[j % 3][1] for j in range(N_JOINTS)])
    lo.setflags(write=False)
    hi.setflags(write=False)
    return lo, hi


def checked_positions(geometry: LegGeometry, positions_rad: object) -> FloatArray:
    """``positions_rad`` as a float (18,) array inside the joint limits.

    Raises :class:`InvalidCommand` for a wrong shape or a non-finite value and
    :class:`JointLimitViolation` naming the first joint outside its limits.
    """
    q = np.asarray(positions_rad, dtype=np.float64)
    if q.shape != (N_JOINTS,):
        raise InvalidCommand(f"joint command must have shape ({N_JOINTS},), not {q.shape}")
    if not np.all(np.isfinite(q)):
        raise InvalidCommand("joint command contains a non-finite value")
    lo, hi = joint_limit_arrays(geometry)
    bad = np.flatnonzero((q < lo - LIMIT_TOLERANCE_RAD) | (q > hi + LIMIT_TOLERANCE_RAD))
    if bad.size:
        j = int(bad[0])
        raise JointLimitViolation(
            f"{JOINT_NAMES[j]} target {np.degrees(q[j]):.2f}° is outside "
            f"[{np.degrees(lo[j]):.2f}°, {np.degrees(hi[j]):.2f}°]"
        )
    return np.clip(q, lo, hi)
