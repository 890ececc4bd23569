"""The standing robot stays where it is: 30 s of sim time on a flat floor."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from hexapod.sim import GRAVITY_M_S2, SimHardware
from robot_core.config import RobotConfig, with_ideal_sensors
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles

CONFIG = with_ideal_sensors(RobotConfig())
"""The physics is under test here, read through exact sensors (tests/sim/test_noise.py has the
imperfect ones)."""


def _tilt_deg(quaternion) -> float:
    R = np.array(p.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
    return math.degrees(math.acos(np.clip(R[2, 2], -1.0, 1.0)))


def test_standing_pose_is_held_for_30_s() -> None:
    q = standing_joint_angles(CONFIG)
    weight = CONFIG.mass.total_kg * GRAVITY_M_S2
    with SimHardware(CONFIG) as sim:
        first = sim.reset(q, seed=0)
        start = np.array(first.ground_truth.position_m)
        # Body rests on its feet: FK height plus the foot sphere, less a little sink.
        expected_z = CONFIG.stance.body_height_m + CONFIG.sim.foot_radius_m
        assert abs(start[2] - expected_z) < 0.003
        steps = round(30.0 / CONFIG.gait.period_s)
        for k in range(steps):
            frame = sim.step(JointCommand(k * CONFIG.gait.period_s, q))
            assert np.all(np.isfinite(frame.joint_positions_rad))
            assert np.all(frame.foot_force_n > 0.5), frame.foot_force_n
            assert abs(frame.foot_force_n.sum() - weight) < 0.1 * weight
            assert frame.ground_truth.non_foot_contacts == ()
        assert frame.stamp_s == 30.0 or abs(frame.stamp_s - 30.0) < 1e-9
        end = np.array(frame.ground_truth.position_m)
        assert np.linalg.norm(end - start) < 0.01
        assert _tilt_deg(frame.ground_truth.quaternion_xyzw) < 1.0
        gz = frame.imu.linear_acceleration_m_s2
        assert abs(gz[2] - GRAVITY_M_S2) < 0.2 and abs(gz[0]) < 0.2 and abs(gz[1]) < 0.2
        assert np.abs(frame.imu.angular_velocity_rad_s).max() < 0.01
