"""The depth camera plug-in on the simulated robot: rate, keys, geometry, shiny boxes, seeds."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hexapod.sim import Box, create_hardware, get_scene
from hexapod.sim.camera import DepthEffects
from hexapod.sim.depth import DepthSensor
from robot_core.config import RobotConfig
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles
from robot_core.perception import CameraConfig, DepthImage, depth_to_points

CONFIG = RobotConfig()
Q = standing_joint_angles(CONFIG)
SMALL = CameraConfig(width_px=80, height_px=60)


def _world_points(sim, depth: np.ndarray, camera: CameraConfig) -> np.ndarray:
    sensor = next(s for s in sim.sensors if isinstance(s, DepthSensor))
    return sensor.camera.T_world_camera().apply(depth_to_points(depth, camera.intrinsics))


def test_frames_come_at_10_hz_with_their_stamps() -> None:
    with create_hardware(CONFIG, camera_config=SMALL) as sim:
        assert sim.info.has_depth_camera
        frames = [sim.reset(Q, seed=0)]
        frames += [sim.step(JointCommand(0.0, Q)) for _ in range(40)]
        with_depth = [i for i, f in enumerate(frames) if f.depth is not None]
        assert with_depth == list(range(0, 41, 4))  # the reset frame, then every 4th tick
        for i in with_depth:
            image = frames[i].depth
            assert isinstance(image, DepthImage)
            depth = image.depth_m
            assert depth.shape == (60, 80) and depth.dtype == np.float32
            assert np.all(np.isfinite(depth)) and depth.min() >= 0.0
            assert image.stamp_s == pytest.approx(frames[i].stamp_s)
        for f in frames:
            assert not {"depth", "depth_m", "depth_stamp_s"} & set(f.extras)


def test_camera_off_has_no_depth() -> None:
    with create_hardware(CONFIG, camera=False) as sim:
        assert not sim.info.has_depth_camera
        assert sim.reset(Q).depth is None


def test_the_obstacle_box_is_seen_where_it_is() -> None:
    box = get_scene("obstacle-box").boxes[0]
    near_face_x = box.center_m[0] - box.size_m[0] / 2
    with create_hardware(CONFIG, scene="obstacle-box", camera_config=SMALL) as sim:
        depth = sim.reset(Q, seed=0).depth.depth_m
        pts = _world_points(sim, depth, SMALL)
        on_face = pts[pts[:, 2] > 0.03]  # above the floor: only the box is there
        assert len(on_face) > 50
        assert np.abs(on_face[:, 0] - near_face_x).max() < 0.01
        assert np.abs(on_face[:, 1]).max() <= box.size_m[1] / 2 + 0.01
        off_box = (pts[:, 0] < near_face_x - 0.01) | (np.abs(pts[:, 1]) > 0.16)
        assert off_box.sum() > 100
        assert np.abs(pts[off_box, 2]).max() < 0.005  # the rest is floor


def test_shiny_boxes_return_nothing_also_when_added_at_runtime() -> None:
    scene = dataclasses.replace(
        get_scene("obstacle-box"),
        name="shiny-box",
        boxes=(dataclasses.replace(get_scene("obstacle-box").boxes[0], shiny=True),),
    )
    with create_hardware(CONFIG, scene=scene, camera_config=SMALL) as sim:
        depth = sim.reset(Q, seed=0).depth.depth_m
        pts = _world_points(sim, depth, SMALL)
        assert (pts[:, 2] > 0.03).sum() == 0  # the floor is seen, the box is not
        assert len(pts) > 100
        sim.world.remove_box("obstacle")
        sim.world.add_box(Box("mirror", (1.5, 0.0, 0.15), (0.3, 0.3, 0.3), shiny=True))
        sim.world.add_box(Box("crate", (1.5, 0.5, 0.15), (0.3, 0.3, 0.3)))
        frame = sim.step(JointCommand(0.0, Q))
        while frame.depth is None:
            frame = sim.step(JointCommand(0.0, Q))
        pts = _world_points(sim, frame.depth.depth_m, SMALL)
        high = pts[pts[:, 2] > 0.03]
        assert len(high) > 10 and high[:, 1].min() > 0.3  # only the crate, not the mirror


def test_shiny_floor_leaves_only_obstacles() -> None:
    scene = dataclasses.replace(get_scene("obstacle-box"), name="shiny-floor", shiny_floor=True)
    with create_hardware(CONFIG, scene=scene, camera_config=SMALL) as sim:
        depth = sim.reset(Q, seed=0).depth.depth_m
        pts = _world_points(sim, depth, SMALL)
        assert len(pts) > 50 and pts[:, 2].min() > 0.0


def test_noisy_depth_follows_the_seed() -> None:
    effects = DepthEffects(noise_coeff_per_m=0.0014)

    def first_depth(seed: int) -> np.ndarray:
        with create_hardware(
            CONFIG, scene="room", camera_config=SMALL, depth_effects=effects
        ) as sim:
            sim.reset(Q, seed=seed)
            for _ in range(4):
                frame = sim.step(JointCommand(0.0, Q))
            return frame.depth.depth_m

    a, b, c = first_depth(1), first_depth(1), first_depth(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
