import math

import numpy as np

from hexapod.server.view3d import (
    TIBIA_CONTACT_RGB,
    TIBIA_RGB,
    body_pose,
    leg_segments,
    quaternion_wxyz,
)
from robot_core.config import RobotConfig
from robot_core.kinematics.body import BodyKinematics
from robot_core.messages import Pose2D
from tests.bus.fakes import make_state


def test_eighteen_segments_posed_from_the_joint_angles() -> None:
    kinematics = BodyKinematics(RobotConfig())
    state = make_state()
    points, colors = leg_segments(kinematics, state)
    assert points.shape == (18, 2, 3) and colors.shape == (18, 2, 3)
    feet = kinematics.fk(np.asarray(state.joint_positions_rad))
    # The end of each tibia segment is the foot the kinematics puts there.
    assert np.allclose(points[2::3, 1], feet, atol=1e-6)
    # Segments chain: each starts where the previous one ended.
    assert np.allclose(points[0::3, 1], points[1::3, 0]) and np.allclose(
        points[1::3, 1], points[2::3, 0]
    )
    contacts = state.foot_contacts
    for leg in range(6):
        expected = TIBIA_CONTACT_RGB if contacts[leg] else TIBIA_RGB
        assert tuple(colors[3 * leg + 2, 0]) == expected


def test_body_pose_prefers_ground_truth_and_falls_back_to_odometry() -> None:
    state = make_state(x_m=0.7)
    position, wxyz = body_pose(state, 0.09)
    assert position == (0.7, 0.0, 0.1) and wxyz == (1.0, 0.0, 0.0, 0.0)
    import msgspec

    odom_only = msgspec.structs.replace(
        state, pose_truth=None, pose_odom=Pose2D(1.0, 2.0, math.pi / 2)
    )
    position, wxyz = body_pose(odom_only, 0.09)
    assert position == (1.0, 2.0, 0.09)
    assert np.allclose(wxyz, (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)))


def test_quaternion_matches_rotation_rpy() -> None:
    from robot_core.rotations import rotation_rpy

    roll, pitch, yaw = 0.3, -0.2, 1.1
    w, x, y, z = quaternion_wxyz(roll, pitch, yaw)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    assert np.allclose(R, rotation_rpy(roll, pitch, yaw))
