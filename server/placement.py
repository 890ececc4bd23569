"""Robots of a shared world drawn in one frame: where another robot's frame lies in ours.

Every robot reports its pose in its own start frame. Robots of one shared simulated world
also say where that frame is in the world (``SceneInfo.start_pose_world``, ``(x, y, yaw)``).
The 3D view draws in the frame of its reference robot (the first online one); another robot's
pose is then placed by ``T_ref_other = T_world_ref⁻¹ · T_world_other``. Robots not in a shared
world (no start pose) are drawn unplaced, overlaid at their own origins as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Wxyz = tuple[float, float, float, float]
Xyz = tuple[float, float, float]
StartPose = tuple[float, float, float]
"""(x m, y m, yaw rad) of a start frame in the shared world."""


@dataclass(frozen=True)
class Placement:
    """A planar rigid transform (yaw about +z, then a translation on the floor)."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0

    def point(self, p: Xyz) -> Xyz:
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return (self.x_m + c * p[0] - s * p[1], self.y_m + s * p[0] + c * p[1], p[2])

    def orientation(self, q: Wxyz) -> Wxyz:
        """``q_yaw ⊗ q`` (wxyz)."""
        cw, cz = math.cos(self.yaw_rad / 2.0), math.sin(self.yaw_rad / 2.0)
        w, x, y, z = q
        return (cw * w - cz * z, cw * x - cz * y, cw * y + cz * x, cw * z + cz * w)


def placement(reference: StartPose | None, other: StartPose | None) -> Placement | None:
    """``T_ref_other`` for two robots of one shared world; ``None`` if either has no start
    pose (each in its own world: nothing to place)."""
    if reference is None or other is None:
        return None
    rx, ry, ryaw = reference
    ox, oy, oyaw = other
    c, s = math.cos(ryaw), math.sin(ryaw)
    dx, dy = ox - rx, oy - ry
    return Placement(
        c * dx + s * dy, -s * dx + c * dy, math.atan2(math.sin(oyaw - ryaw), math.cos(oyaw - ryaw))
    )
