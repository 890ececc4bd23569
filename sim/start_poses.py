"""Where robots start in a shared world, and the planar transform of each robot's start frame.

A robot's *start frame* is the frame robot-core works in (odometry, map, goals: centred on its
start, x forward at start, y left, z up from the floor; docs/conventions.md). In a world
shared by several robots each one starts somewhere else; :class:`StartPose` is that start frame
in the shared world (``T_world_start``: a yaw about +z and a translation on the floor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_core.errors import ConfigError

DEFAULT_SPACING_M = 0.8
"""Sideways gap (m) between neighbouring robots of :func:`row_starts` (footprint ≈ 0.5 m)."""


@dataclass(frozen=True)
class StartPose:
    """``T_world_start``: a robot's start frame in the shared world (m, m, rad)."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in (self.x_m, self.y_m, self.yaw_rad)):
            raise ConfigError(f"a start pose needs finite values, not {self}")

    def to_world(self, x_m: float, y_m: float) -> tuple[float, float]:
        """A point of the start frame in the world frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return (self.x_m + c * x_m - s * y_m, self.y_m + s * x_m + c * y_m)

    def to_start(self, x_m: float, y_m: float) -> tuple[float, float]:
        """A point of the world frame in the start frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        dx, dy = x_m - self.x_m, y_m - self.y_m
        return (c * dx + s * dy, -s * dx + c * dy)

    def quaternion_xyzw(self) -> tuple[float, float, float, float]:
        """The start frame's rotation (a yaw about +z) as a quaternion (x, y, z, w)."""
        return (0.0, 0.0, math.sin(self.yaw_rad / 2.0), math.cos(self.yaw_rad / 2.0))


def row_starts(count: int, spacing_m: float = DEFAULT_SPACING_M) -> tuple[StartPose, ...]:
    """``count`` robots side by side, all facing +x: the first at the origin, the others
    alternately to its left and right (y = +s, −s, +2s, −2s, …)."""
    if count < 1:
        raise ConfigError(f"a shared world needs at least one robot, not {count}")
    if not (math.isfinite(spacing_m) and spacing_m > 0.0):
        raise ConfigError(f"robot spacing must be > 0 m, not {spacing_m}")
    starts = []
    for k in range(count):
        rank = (k + 1) // 2
        side = 1.0 if k % 2 == 1 else -1.0
        starts.append(StartPose(0.0, side * rank * spacing_m if k else 0.0, 0.0))
    return tuple(starts)
