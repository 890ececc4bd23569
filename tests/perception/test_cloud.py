"""Eq. 2.2: depth → points, against planes whose depth image is known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from robot_core.errors import ConfigError
from robot_core.perception import CameraConfig, CameraIntrinsics, depth_to_points


def plane_depth(k: CameraIntrinsics, n: np.ndarray, d: float) -> np.ndarray:
    """Depth image of the plane n·p = d seen by camera k (optical frame)."""
    i, j = np.meshgrid(np.arange(k.width_px), np.arange(k.height_px))
    ray = np.stack([(i - k.cx_px) / k.fx_px, (j - k.cy_px) / k.fy_px, np.ones(i.shape)], -1)
    return d / (ray @ n)


@settings(max_examples=60, deadline=None)
@given(
    w=st.integers(8, 64),
    h=st.integers(8, 48),
    fov=st.floats(20.0, 90.0),
    tilt_x=st.floats(-0.5, 0.5),
    tilt_y=st.floats(-0.5, 0.5),
    dist=st.floats(0.5, 4.0),
    decimation=st.integers(1, 5),
)
def test_points_lie_on_the_plane_and_reproject(w, h, fov, tilt_x, tilt_y, dist, decimation):
    k = CameraConfig(width_px=w, height_px=h, vertical_fov_deg=fov).intrinsics
    n = np.array([math.sin(tilt_x), math.sin(tilt_y), 1.0])
    n /= np.linalg.norm(n)
    depth = plane_depth(k, n, dist)
    assume(bool((depth > 0).all()))  # the plane is in front of every pixel
    pts = depth_to_points(depth, k, decimation)
    rows, cols = len(range(0, h, decimation)), len(range(0, w, decimation))
    assert pts.shape == (rows * cols, 3)
    np.testing.assert_allclose(pts @ n, dist, rtol=1e-5)
    # Reprojection: the first point is pixel (0, 0), the second pixel (decimation, 0).
    u = k.fx_px * pts[:, 0] / pts[:, 2] + k.cx_px
    v = k.fy_px * pts[:, 1] / pts[:, 2] + k.cy_px
    jj, ii = np.meshgrid(np.arange(0, h, decimation), np.arange(0, w, decimation), indexing="ij")
    np.testing.assert_allclose(u, ii.ravel(), atol=1e-3)
    np.testing.assert_allclose(v, jj.ravel(), atol=1e-3)


def test_fronto_parallel_wall_matches_eq_2_2_by_hand():
    k = CameraIntrinsics(4, 3, fx_px=2.0, fy_px=4.0, cx_px=2.0, cy_px=1.0)
    depth = np.full((3, 4), 2.0)
    pts = depth_to_points(depth, k).reshape(3, 4, 3)
    # pixel i=0, j=0: x = (0 - 2)·2/2 = -2, y = (0 - 1)·2/4 = -0.5
    np.testing.assert_allclose(pts[0, 0], [-2.0, -0.5, 2.0])
    np.testing.assert_allclose(pts[2, 3], [1.0, 0.5, 2.0])


def test_invalid_pixels_are_dropped_not_propagated():
    k = CameraConfig(width_px=6, height_px=4).intrinsics
    depth = np.full((4, 6), 1.5, dtype=np.float32)
    depth[0, 0] = 0.0
    depth[1, 1] = np.nan
    depth[2, 2] = np.inf
    depth[3, 3] = -1.0
    depth[3, 4] = 9.0
    pts = depth_to_points(depth, k, max_depth_m=3.5)
    assert pts.shape == (24 - 5, 3)
    assert np.isfinite(pts).all()
    assert depth_to_points(np.zeros((4, 6)), k).shape == (0, 3)


def test_wrong_shape_and_bad_decimation_are_refused():
    k = CameraConfig().intrinsics
    with pytest.raises(ValueError):
        depth_to_points(np.ones((10, 10)), k)
    with pytest.raises(ValueError):
        depth_to_points(np.ones((240, 320)), k, decimation=0)


def test_camera_config_is_the_thesis_xtion_and_validated():
    cfg = CameraConfig()
    assert (cfg.width_px, cfg.height_px) == (320, 240)
    assert abs(cfg.horizontal_fov_deg - 58.0) < 0.5
    assert (cfg.min_range_m, cfg.max_range_m, cfg.rate_hz) == (0.8, 3.5, 10.0)
    k = cfg.intrinsics
    assert (k.cx_px, k.cy_px) == (160.0, 119.0)
    with pytest.raises(ConfigError):
        CameraConfig(min_range_m=4.0)
    with pytest.raises(ConfigError):
        CameraConfig(rate_hz=0.0)


def test_mount_looks_forward_and_down():
    T = CameraConfig().T_body_camera()
    z_axis = T.R[:, 2]  # optical axis in the body frame
    assert z_axis[0] > 0.9 and z_axis[2] < -0.2  # forward, pitched down 15°
    np.testing.assert_allclose(T.R[:, 0], [0.0, -1.0, 0.0], atol=1e-12)  # image x = body right
    np.testing.assert_allclose(T.R @ T.R.T, np.eye(3), atol=1e-12)
