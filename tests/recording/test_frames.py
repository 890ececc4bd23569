"""The recording's transforms are the robot's kinematics: feet where the FK puts them."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexapod.recording import frames
from robot_core.config import RobotConfig
from robot_core.kinematics import BodyKinematics
from robot_core.rotations import rotation_rpy

CONFIG = RobotConfig()


def _matrix(q: tuple[float, float, float, float]) -> np.ndarray:
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def _compose(chain: list[frames.Transform], root: str) -> dict[str, np.ndarray]:
    """4×4 pose of every frame in ``root``."""
    poses = {root: np.eye(4)}
    for t in chain:  # parents come before children in the chain
        T = np.eye(4)
        T[:3, :3] = _matrix(t.rotation_xyzw)
        T[:3, 3] = t.translation_m
        poses[t.child] = poses[t.parent] @ T
    return poses


def _feet(chain: list[frames.Transform]) -> np.ndarray:
    poses = _compose(chain, "body")
    return np.array([poses[f"{leg}_foot"][:3, 3] for leg in ("RF", "RM", "RR", "LF", "LM", "LR")])


angles = st.lists(st.floats(-0.6, 0.6), min_size=18, max_size=18)


@settings(max_examples=40, deadline=None)
@given(angles)
def test_foot_frames_are_where_the_kinematics_put_the_feet(q: list[float]) -> None:
    chain = frames.leg_transforms(CONFIG, tuple(q))
    expected = BodyKinematics(CONFIG).fk(np.array(q))
    np.testing.assert_allclose(_feet(chain), expected, atol=1e-9)


def test_control_a_wrong_joint_order_misplaces_the_feet() -> None:
    q = np.array([0.3, 0.5, -0.4] * 6)
    swapped = np.array([0.5, 0.3, -0.4] * 6)  # femur and coxa exchanged
    chain = frames.leg_transforms(CONFIG, tuple(swapped))
    assert np.abs(_feet(chain) - BodyKinematics(CONFIG).fk(q)).max() > 0.01


def test_every_link_has_one_parent_and_the_chain_reaches_the_body() -> None:
    chain = frames.leg_transforms(CONFIG, (0.0,) * 18)
    children = [t.child for t in chain]
    assert len(children) == len(set(children)) == 24
    assert set(children) | {"body"} == set(frames.link_frames())


def test_bad_joint_count_is_refused() -> None:
    with pytest.raises(ValueError, match="18 joint angles"):
        frames.leg_transforms(CONFIG, (0.0,) * 17)


@settings(max_examples=50, deadline=None)
@given(st.floats(-3, 3), st.floats(-1.4, 1.4), st.floats(-3, 3))
def test_quaternions_agree_with_the_rotation_module(roll: float, pitch: float, yaw: float) -> None:
    R = rotation_rpy(roll, pitch, yaw)
    np.testing.assert_allclose(_matrix(frames.quat_from_rpy(roll, pitch, yaw)), R, atol=1e-9)
    np.testing.assert_allclose(_matrix(frames.quat_from_matrix(R)), R, atol=1e-9)


def test_camera_frame_looks_forward_and_down() -> None:
    cam = frames.camera_transform(CONFIG.perception.camera)
    z_axis = _matrix(cam.rotation_xyzw)[:, 2]  # optical z in the body frame
    assert z_axis[0] > 0.9 and z_axis[2] < 0  # forward, pitched 15° down
