"""The 3D view's follow camera: keep the robot in view and at a readable size.

Pure geometry (world frame, metres): :func:`follow` moves the camera's look-at point to the
robot and keeps the operator's viewing direction (so orbiting still works while following),
with the distance held within [``min_m``, ``max_m``] and the eye above the floor;
:func:`framed` is the "frame robot" view, behind and to the left of the robot's heading.
"""

from __future__ import annotations

import math

Vec3 = tuple[float, float, float]

#: The default viewing distance and the band the follow camera keeps the distance in.
FRAME_DISTANCE_M = 0.9
MIN_DISTANCE_M = 0.45
MAX_DISTANCE_M = 1.2
#: The eye stays at least this high above the look-at point, as a fraction of the distance.
MIN_ELEVATION = 0.3
#: How far (m) the robot must move before a following camera is moved again.
FOLLOW_STEP_M = 0.01


def follow(
    eye_m: Vec3,
    look_at_m: Vec3,
    target_m: Vec3,
    min_m: float = MIN_DISTANCE_M,
    max_m: float = MAX_DISTANCE_M,
) -> tuple[Vec3, Vec3]:
    """(eye, look_at) looking at ``target_m`` from the current direction, distance clamped."""
    ox, oy, oz = (eye_m[i] - look_at_m[i] for i in range(3))
    d = math.sqrt(ox * ox + oy * oy + oz * oz)
    if d < 1e-6:
        ox, oy, oz, d = -0.8, -0.5, 0.55, math.sqrt(0.8**2 + 0.5**2 + 0.55**2)
    dist = min(max_m, max(min_m, d))
    ux, uy, uz = ox / d, oy / d, oz / d
    if uz < MIN_ELEVATION:  # never from below or along the floor
        horizontal = math.hypot(ux, uy) or 1.0
        scale = math.sqrt(1 - MIN_ELEVATION**2) / horizontal
        ux, uy, uz = ux * scale, uy * scale, MIN_ELEVATION
    eye = (target_m[0] + ux * dist, target_m[1] + uy * dist, target_m[2] + uz * dist)
    return eye, target_m


def framed(
    target_m: Vec3, yaw_rad: float, distance_m: float = FRAME_DISTANCE_M
) -> tuple[Vec3, Vec3]:
    """(eye, look_at): the robot seen from behind-left of its heading, ``distance_m`` away."""
    bx, by, bz = -0.8, 0.5, 0.55  # body frame: behind, to the left, above
    n = math.sqrt(bx * bx + by * by + bz * bz)
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    wx, wy = c * bx - s * by, s * bx + c * by
    k = distance_m / n
    eye = (target_m[0] + wx * k, target_m[1] + wy * k, target_m[2] + bz * k)
    return eye, target_m


#: The fastest slow orbit the kiosk may ask for (rad/s): a turn in about 30 s.
MAX_ORBIT_RAD_S = 0.2


def orbited(eye_m: Vec3, look_at_m: Vec3, angle_rad: float) -> Vec3:
    """The eye turned by ``angle_rad`` (counter-clockwise seen from above) about the vertical
    through ``look_at_m``; its height and distance are kept."""
    ox, oy = eye_m[0] - look_at_m[0], eye_m[1] - look_at_m[1]
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return (look_at_m[0] + c * ox - s * oy, look_at_m[1] + s * ox + c * oy, eye_m[2])
