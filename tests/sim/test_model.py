"""The generated URDF agrees with robot_core's kinematics, limits and masses."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexapod.sim.model import load_robot, robot_urdf
from robot_core.config import RobotConfig
from robot_core.kinematics import BodyKinematics
from robot_core.model import JOINT_NAMES, LEG_NAMES

CONFIG = RobotConfig()
KIN = BodyKinematics(CONFIG)


@pytest.fixture(scope="module")
def urdf_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "hexapod.urdf"
    path.write_text(robot_urdf(CONFIG))
    return path


@pytest.fixture(scope="module")
def fixed_robot(urdf_path):
    cid = p.connect(p.DIRECT)
    yield cid, load_robot(cid, urdf_path, fixed_base=True)
    p.disconnect(physicsClientId=cid)


def _angles(draw_unit: list[float]) -> np.ndarray:
    return np.array(
        [
            lo + u * (hi - lo)
            for u, (lo, hi) in zip(draw_unit, CONFIG.leg.limits_rad * 6, strict=True)
        ]
    )


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=18, max_size=18))
def test_foot_links_match_fk(fixed_robot, unit) -> None:
    cid, robot = fixed_robot
    q = _angles(unit)
    for joint, angle in zip(robot.joint_indices, q, strict=True):
        p.resetJointState(robot.body_id, joint, float(angle), physicsClientId=cid)
    states = p.getLinkStates(
        robot.body_id,
        list(robot.foot_links),
        computeForwardKinematics=True,
        physicsClientId=cid,
    )
    feet = np.array([s[4] for s in states])
    assert np.abs(feet - KIN.fk(q)).max() < 1e-6


def test_joint_names_limits_effort_velocity(fixed_robot) -> None:
    cid, robot = fixed_robot
    for k, joint in enumerate(robot.joint_indices):
        info = p.getJointInfo(robot.body_id, joint, physicsClientId=cid)
        assert info[1].decode() == JOINT_NAMES[k]
        assert info[2] == p.JOINT_REVOLUTE
        lo, hi = CONFIG.leg.limits_rad[k % 3]
        assert info[8] == pytest.approx(lo) and info[9] == pytest.approx(hi)
        assert info[10] == pytest.approx(CONFIG.servo.stall_torque_nm)
        assert info[11] == pytest.approx(CONFIG.servo.no_load_speed_rad_s)
    names = set(robot.link_names.values())
    for leg in LEG_NAMES:
        assert {f"{leg}_coxa", f"{leg}_femur", f"{leg}_tibia", f"{leg}_foot"} <= names


def test_total_mass_matches_config(urdf_path) -> None:
    cid = p.connect(p.DIRECT)
    try:
        robot = load_robot(cid, urdf_path)
        masses = [
            p.getDynamicsInfo(robot.body_id, link, physicsClientId=cid)[0]
            for link in range(-1, p.getNumJoints(robot.body_id, physicsClientId=cid))
        ]
        assert sum(masses) == pytest.approx(CONFIG.mass.total_kg, rel=1e-6)
        assert all(m > 0 for m in masses)
    finally:
        p.disconnect(physicsClientId=cid)


def test_urdf_follows_config() -> None:
    longer = RobotConfig(leg=type(CONFIG.leg)(tibia_m=0.15))
    assert robot_urdf(longer) != robot_urdf(CONFIG)
    assert f'xyz="0 0 {-0.15:.9g}"' in robot_urdf(longer)
    assert math.isfinite(CONFIG.mass.total_kg)
