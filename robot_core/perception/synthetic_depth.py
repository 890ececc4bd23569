"""Exact depth images of axis-aligned boxes on a floor, by ray casting (no PyBullet).

For tests, benchmarks and scenarios that need a depth frame with known geometry. Rays go
through pixel centres of the pinhole model of Eq. 2.2; depth is the distance along the
optical axis; pixels outside the camera's range or hitting nothing are 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.perception.camera_model import CameraConfig
from robot_core.perception.frames import RigidTransform


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in the world frame: centre and half extents (m)."""

    center_m: tuple[float, float, float]
    half_extents_m: tuple[float, float, float]


def render_depth(
    camera: CameraConfig,
    T_world_camera: RigidTransform,
    boxes: Sequence[Box] = (),
    floor_z_m: float | None = 0.0,
) -> npt.NDArray[np.float32]:
    """Depth image (H, W) float32 in metres of ``boxes`` and the floor ``z = floor_z_m``."""
    k = camera.intrinsics
    i, j = np.meshgrid(np.arange(k.width_px), np.arange(k.height_px))
    d_cam = np.stack(
        [(i - k.cx_px) / k.fx_px, (j - k.cy_px) / k.fy_px, np.ones(i.shape)], axis=-1
    ).reshape(-1, 3)
    d_world = d_cam @ T_world_camera.R.T  # ray direction scaled so optical z = 1
    o = T_world_camera.t
    best = np.full(d_world.shape[0], np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        if floor_z_m is not None:
            t = (floor_z_m - o[2]) / d_world[:, 2]
            best = np.where((t > 0) & np.isfinite(t), np.minimum(best, t), best)
        for box in boxes:
            c = np.asarray(box.center_m)
            h = np.asarray(box.half_extents_m)
            inv = 1.0 / d_world
            t1 = (c - h - o) * inv
            t2 = (c + h - o) * inv
            t_near = np.nanmax(np.minimum(t1, t2), axis=1)
            t_far = np.nanmin(np.maximum(t1, t2), axis=1)
            hit = (t_far >= t_near) & (t_near > 0)
            best = np.where(hit, np.minimum(best, t_near), best)
    depth = best.reshape(k.height_px, k.width_px)  # t is the optical-axis depth (d_cam z = 1)
    depth = np.where((depth >= camera.min_range_m) & (depth <= camera.max_range_m), depth, 0.0)
    return depth.astype(np.float32)
