"""Depth image → point cloud in the camera optical frame (thesis Eq. 2.2), vectorized.

``(x, y, z) = ((i − cx)·z / fx, (j − cy)·z / fy, z)`` for column ``i``, row ``j`` and depth
``z = I_d(j, i)`` in metres along the optical axis (x right, y down, z forward).
"""

from __future__ import annotations

import functools

import numpy as np
import numpy.typing as npt

from robot_core.perception.camera_model import CameraIntrinsics

FloatArray = npt.NDArray[np.float64]


@functools.lru_cache(maxsize=16)
def _ray_slopes(
    intrinsics: CameraIntrinsics, decimation: int
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Per kept pixel: (i − cx)/fx and (j − cy)/fy, shaped like the decimated image."""
    i = np.arange(0, intrinsics.width_px, decimation, dtype=np.float64)
    j = np.arange(0, intrinsics.height_px, decimation, dtype=np.float64)
    sx = (i - intrinsics.cx_px) / intrinsics.fx_px
    sy = (j - intrinsics.cy_px) / intrinsics.fy_px
    gx, gy = np.meshgrid(sx, sy)
    gx32, gy32 = gx.astype(np.float32), gy.astype(np.float32)
    gx32.setflags(write=False)
    gy32.setflags(write=False)
    return gx32, gy32


def depth_to_points(
    depth_m: npt.ArrayLike,
    intrinsics: CameraIntrinsics,
    decimation: int = 1,
    max_depth_m: float = float("inf"),
) -> FloatArray:
    """Points (N, 3) in the optical frame, metres, for every valid pixel.

    ``depth_m`` is (H, W) matching ``intrinsics``; every ``decimation``-th row and column is
    kept (the thesis used 5). Zeros, negatives, NaN, inf and depths beyond ``max_depth_m`` are
    dropped, so a frame with no returns gives an empty (0, 3) array. Raises ``ValueError`` for
    a wrongly shaped image or a decimation below 1.
    """
    depth = np.asarray(depth_m)
    if depth.shape != (intrinsics.height_px, intrinsics.width_px):
        raise ValueError(
            f"depth image is {depth.shape}, intrinsics say "
            f"({intrinsics.height_px}, {intrinsics.width_px})"
        )
    if decimation < 1:
        raise ValueError("decimation must be >= 1")
    z = depth[::decimation, ::decimation].astype(np.float32, copy=False)
    sx, sy = _ray_slopes(intrinsics, decimation)
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(z) & (z > 0.0) & (z <= max_depth_m)
    zv = z[valid]
    out = np.empty((zv.size, 3), dtype=np.float64)
    out[:, 0] = sx[valid] * zv
    out[:, 1] = sy[valid] * zv
    out[:, 2] = zv
    return out
