"""The simulated depth camera: its cloud lands on the true geometry of a PyBullet scene."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from hexapod.sim.camera import DepthCamera, DepthEffects, buffer_to_depth, incidence_cosine
from robot_core.perception import CameraConfig, DepthImage, depth_to_points

BOX_CENTER = np.array([2.0, 0.3, 0.3])
BOX_HALF = np.array([0.1, 0.4, 0.3])


def _box(cid: int, half, pos, mass: float = 0.0) -> int:
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=cid)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=cid)
    return p.createMultiBody(mass, col, vis, list(pos), physicsClientId=cid)


@pytest.fixture
def scene():
    cid = p.connect(p.DIRECT)
    try:
        floor = _box(cid, (5, 5, 0.01), (0, 0, -0.01))
        base = _box(cid, (0.05, 0.05, 0.02), (0.0, 0.0, 0.09))
        box = _box(cid, BOX_HALF, BOX_CENTER)
        yield cid, base, floor, box
    finally:
        p.disconnect(cid)


def surface_error(pts: np.ndarray) -> np.ndarray:
    """Distance of world points to the nearest true surface (floor z = 0 or the box)."""
    q = np.abs(pts - BOX_CENTER) - BOX_HALF
    d_box = np.abs(np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0))
    return np.minimum(d_box, np.abs(pts[:, 2]))


def test_cloud_lands_on_the_true_geometry(scene):
    cid, base, _, _ = scene
    cam = DepthCamera(cid, base, CameraConfig())
    depth = cam.render()
    assert depth.shape == (240, 320) and depth.dtype == np.float32
    valid = depth[depth > 0]
    assert valid.size > 10_000 and valid.min() >= 0.8 and valid.max() <= 3.5
    pts = cam.T_world_camera().apply(depth_to_points(depth, cam.config.intrinsics))
    assert surface_error(pts).max() < 0.01
    assert (pts[:, 2] > 0.05).sum() > 2000  # the box face is seen, not just the floor


def test_a_shifted_principal_point_would_miss(scene):
    """Guards the measured renderer convention (W/2, H/2 − 1): (W−1)/2, (H−1)/2 is off by > 5 mm."""
    cid, base, _, _ = scene
    cam = DepthCamera(cid, base, CameraConfig())
    depth = cam.render()
    wrong = CameraConfig(principal_point_px=(159.5, 119.5)).intrinsics
    pts = cam.T_world_camera().apply(depth_to_points(depth, wrong))
    assert surface_error(pts).max() > 0.005


def test_mount_follows_the_body(scene):
    cid, base, _, _ = scene
    cam = DepthCamera(cid, base, CameraConfig())
    yaw = math.radians(30)
    p.resetBasePositionAndOrientation(
        base, [0.5, -0.2, 0.09], p.getQuaternionFromEuler([0, 0, yaw]), physicsClientId=cid
    )
    T = cam.T_world_camera()
    expected = np.array([0.5 + 0.13 * math.cos(yaw), -0.2 + 0.13 * math.sin(yaw), 0.14])
    np.testing.assert_allclose(T.t, expected, atol=1e-9)
    pts = T.apply(depth_to_points(cam.render(), cam.config.intrinsics))
    assert surface_error(pts).max() < 0.01


def test_effects_are_seeded_and_shiny_bodies_return_zeros(scene):
    cid, base, _, box = scene
    clean = DepthCamera(cid, base).render()
    shiny = DepthCamera(cid, base, effects=DepthEffects(shiny_body_ids=frozenset({box}))).render()
    assert (shiny > 0).sum() < (clean > 0).sum() - 2000
    assert np.all((shiny == clean) | (shiny == 0))
    noisy_fx = DepthEffects(noise_coeff_per_m=0.0014, seed=7)
    a = DepthCamera(cid, base, effects=noisy_fx).render()
    b = DepthCamera(cid, base, effects=noisy_fx).render()
    np.testing.assert_array_equal(a, b)
    both = (a > 0) & (clean > 0)
    diff = (a - clean)[both] / clean[both] ** 2
    assert 0.0008 < diff.std() < 0.002  # σ = 0.0014 · z²


def test_grazing_floor_returns_little_while_the_box_face_stays(scene):
    cid, base, _, _ = scene
    clean = DepthCamera(cid, base).render()
    graze = DepthCamera(cid, base, effects=DepthEffects(grazing_dropout_deg=(70.0, 82.0))).render()
    pts_c = DepthCamera(cid, base).T_world_camera()
    k = CameraConfig().intrinsics
    floor_px = np.zeros(clean.shape, dtype=bool)
    z = pts_c.apply(depth_to_points(clean, k))[:, 2]
    floor_px[clean > 0] = np.abs(z) < 1e-3
    assert (graze[floor_px] > 0).mean() < 0.2
    face_px = (clean > 0) & ~floor_px
    assert (graze[face_px] > 0).mean() > 0.8


def test_poll_delivers_frames_at_the_camera_rate(scene):
    cid, base, _, _ = scene
    cam = DepthCamera(cid, base, CameraConfig(width_px=32, height_px=24, rate_hz=10.0))
    frames = [cam.poll(i * 0.025) for i in range(40)]  # 40 Hz control for one second
    got = [f for f in frames if f is not None]
    assert len(got) == 10 and all(isinstance(f, DepthImage) for f in got)
    assert [round(f.stamp_s, 3) for f in got[:3]] == [0.0, 0.1, 0.2]


def test_buffer_conversion_is_metric():
    near, far = 0.02, 10.0
    for z in (0.8, 2.0, 3.5):
        d = (far - far * near / z) / (far - near)
        assert buffer_to_depth(np.array(d), near, far) == pytest.approx(z)


def _incidence_cosine_reference(depth, fx, fy, cx, cy):
    """The formula as first written: 3-vectors, np.cross, rays normalised per point."""
    h, w = depth.shape
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    pts = np.stack([(i - cx) * depth / fx, (j - cy) * depth / fy, depth], axis=-1)
    du, dv = np.zeros_like(pts), np.zeros_like(pts)
    du[:, 1:-1] = pts[:, 2:] - pts[:, :-2]
    dv[1:-1, :] = pts[2:, :] - pts[:-2, :]
    n = np.cross(du, dv)
    norm = np.linalg.norm(n, axis=-1)
    ray = pts / np.maximum(np.linalg.norm(pts, axis=-1, keepdims=True), 1e-12)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.abs(np.einsum("hwk,hwk->hw", n, ray)) / norm
    return np.where(np.isfinite(cos) & (norm > 0), cos, 1.0)


def test_incidence_cosine_equals_the_vector_formula_on_rendered_and_holed_depth(scene):
    cid, base, _, _ = scene
    camera = DepthCamera(cid, base)
    depth = camera.render().astype(np.float64)
    rng = np.random.default_rng(3)
    holed = np.where(rng.random(depth.shape) < 0.1, 0.0, depth)  # dropouts: pixels with no depth
    k = camera.config.intrinsics
    for image in (depth, holed, np.zeros_like(depth)):
        fast = incidence_cosine(image, k.fx_px, k.fy_px, k.cx_px, k.cy_px)
        slow = _incidence_cosine_reference(image, k.fx_px, k.fy_px, k.cx_px, k.cy_px)
        np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12)
    assert 0.05 < float(np.mean(incidence_cosine(depth, k.fx_px, k.fy_px, k.cx_px, k.cy_px))) < 1
