"""Terrain scenes: the robot stands on each start surface; the stone, table, box are where
they should be; the platforms reach their angles and carry the standing robot with them."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from hexapod.sim import (
    PLATFORM_RPY_KEY,
    Platform,
    RockMotion,
    Scene,
    TiltMotion,
    create_hardware,
    get_scene,
    rock_platform_scene,
    tilt_platform_scene,
)
from hexapod.sim.terrain import RF_TOUCHDOWN_2_XY_M, TERRAIN_SCENES
from robot_core.config import RobotConfig
from robot_core.errors import ConfigError
from robot_core.hardware import JointCommand
from robot_core.kinematics import BodyKinematics, standing_joint_angles
from robot_core.model import Leg

CONFIG = RobotConfig()
Q = standing_joint_angles(CONFIG)
STAND_Z = CONFIG.stance.body_height_m + CONFIG.sim.foot_radius_m
WEIGHT_N = CONFIG.mass.total_kg * 9.81


def _hold(sim, seconds: float):
    frame = None
    for _ in range(round(seconds / CONFIG.gait.period_s)):
        frame = sim.step(JointCommand(0.0, Q))
    return frame


@pytest.mark.parametrize("name", [s.name for s in TERRAIN_SCENES])
def test_robot_stands_on_the_start_surface(name: str) -> None:
    scene = get_scene(name)
    with create_hardware(CONFIG, scene=name, camera=False) as sim:
        first = sim.reset(Q, seed=0)
        start = np.array(first.ground_truth.position_m)
        assert start[2] == pytest.approx(scene.start_height_m + STAND_Z, abs=0.003)
        frame = _hold(sim, 1.0 if scene.platform is None else 0.75)  # platforms start at 1 s
        assert frame.ground_truth.non_foot_contacts == ()
        assert np.all(frame.foot_force_n > 1.0), frame.foot_force_n
        assert frame.foot_force_n.sum() == pytest.approx(WEIGHT_N, rel=0.05)
        assert np.linalg.norm(np.array(frame.ground_truth.position_m) - start) < 0.002
        feet = sim.foot_positions_m()
        assert np.abs(feet[:, 2] - (scene.start_height_m + CONFIG.sim.foot_radius_m)).max() < 0.003


def test_table_top_is_0_7_m_and_every_link_is_above_it() -> None:
    scene = get_scene("table")
    top = next(b for b in scene.boxes if b.name == "table_top")
    assert top.center_m[2] + top.size_m[2] / 2 == pytest.approx(0.7)
    assert scene.start_height_m == pytest.approx(0.7)
    assert top.size_m[:2] == (1.2, 1.2)
    with create_hardware(CONFIG, scene="table", camera=False) as sim:
        sim.reset(Q, seed=0)
        boxes = sim.link_aabbs_m()
        assert len(boxes) == 1 + 6 * 4
        lowest = min(lo[2] for lo, _ in boxes.values())
        assert 0.69 < lowest < 0.71  # the foot spheres rest on the top (AABB margin aside)
        positions = sim.link_positions_m()
        np.testing.assert_allclose(positions["RF_foot"], sim.foot_positions_m()[Leg.RF])
        # Ground-truth feet are where FK puts them from the body's pose.
        fk = BodyKinematics(CONFIG).fk(Q)
        np.testing.assert_allclose(sim.foot_positions_m() - positions["body"], fk, atol=0.003)


def test_stone_lies_under_the_right_front_foot_s_second_step() -> None:
    stone = get_scene("stone").boxes[0]
    assert stone.size_m == (0.04, 0.04, 0.02) and stone.is_static
    assert stone.distance_xy_m(*RF_TOUCHDOWN_2_XY_M) == 0.0
    # Clear of every standing foot and of the other feet's paths (|y| of RF only).
    feet = BodyKinematics(CONFIG).fk(Q)
    for leg in Leg:
        assert stone.distance_xy_m(feet[leg, 0], feet[leg, 1]) > 0.05


def test_step_down_edge_is_ten_cm_ahead_of_the_front_feet() -> None:
    scene = get_scene("step-down")
    slab = scene.boxes[0]
    edge_x = slab.center_m[0] + slab.size_m[0] / 2
    front_x = BodyKinematics(CONFIG).fk(Q)[Leg.RF, 0]
    assert edge_x - front_x == pytest.approx(0.10, abs=0.005)
    assert slab.size_m[2] == pytest.approx(0.01) == scene.start_height_m


def test_obstacle_box_is_ahead_and_removable() -> None:
    box = get_scene("obstacle-box").boxes[0]
    assert box.name == "obstacle" and box.size_m == (0.3, 0.3, 0.3)
    assert box.center_m == (1.5, 0.0, 0.15)
    with create_hardware(CONFIG, scene="obstacle-box", camera=False) as sim:
        n = p.getNumBodies(physicsClientId=sim.client_id)
        sim.world.remove_box("obstacle")
        assert p.getNumBodies(physicsClientId=sim.client_id) == n - 1
        sim.reset(Q)
        assert sim.world.box_names() == ()


def _feet_in_plate_frame(sim) -> np.ndarray:
    plate = sim.world.platform
    state = p.getLinkState(plate.body_id, plate.ROLL_JOINT, physicsClientId=sim.client_id)
    R = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    return (sim.foot_positions_m() - np.array(state[4])) @ R


def test_tilt_platform_reaches_its_angle_and_carries_the_robot() -> None:
    scene = tilt_platform_scene("tilt-test", roll_deg=-6.0, pitch_deg=10.0, ramp_s=2.0)
    with create_hardware(CONFIG, scene=scene, camera=False) as sim:
        frame = sim.reset(Q, seed=0)
        np.testing.assert_allclose(frame.extras[PLATFORM_RPY_KEY], 0.0, atol=1e-6)
        feet0 = _feet_in_plate_frame(sim)
        worst = 0.0
        for _ in range(round(3.5 / CONFIG.gait.period_s)):
            frame = sim.step(JointCommand(0.0, Q))
            worst = max(worst, sim.world.platform.reached_within_rad(frame.stamp_s))
            assert frame.ground_truth.non_foot_contacts == ()
        roll, pitch, yaw = frame.extras[PLATFORM_RPY_KEY]
        assert math.degrees(roll) == pytest.approx(-6.0, abs=0.05)
        assert math.degrees(pitch) == pytest.approx(10.0, abs=0.05)
        assert abs(yaw) < 1e-6
        assert math.degrees(worst) < 0.1  # on schedule all the way
        # The robot tilts with the plate and its feet do not slide on it.
        assert np.abs(_feet_in_plate_frame(sim) - feet0).max() < 0.002
        assert np.all(frame.foot_force_n > 1.0)
        body_rpy = p.getEulerFromQuaternion(frame.ground_truth.quaternion_xyzw)
        assert math.degrees(body_rpy[1]) == pytest.approx(10.0, abs=0.5)


def test_rock_platform_rocks_at_its_amplitude_and_frequency() -> None:
    scene = rock_platform_scene("rock-test", pitch_amplitude_deg=8.0, frequency_hz=0.5)
    with create_hardware(CONFIG, scene=scene, camera=False) as sim:
        sim.reset(Q, seed=0)
        feet0 = _feet_in_plate_frame(sim)
        pitch, worst = [], 0.0
        for _ in range(round(6.0 / CONFIG.gait.period_s)):  # ramp 2 s, then 1.5 periods
            frame = sim.step(JointCommand(0.0, Q))
            pitch.append(math.degrees(frame.extras[PLATFORM_RPY_KEY][1]))
            worst = max(worst, sim.world.platform.reached_within_rad(frame.stamp_s))
        late = np.array(pitch[round(3.0 / CONFIG.gait.period_s) :])
        assert late.max() == pytest.approx(8.0, abs=0.1)
        assert late.min() == pytest.approx(-8.0, abs=0.1)
        assert math.degrees(worst) < 0.15  # a lag of ≈ 2 physics steps at 0.25 rad/s
        assert np.abs(_feet_in_plate_frame(sim) - feet0).max() < 0.003
        assert frame.ground_truth.non_foot_contacts == ()


def test_platform_runs_are_deterministic() -> None:
    scene = tilt_platform_scene("tilt-det", roll_deg=4.0, pitch_deg=-4.0, start_s=0.0, ramp_s=0.5)

    def run() -> list[np.ndarray]:
        with create_hardware(CONFIG, scene=scene, camera=False) as sim:
            frames = [sim.reset(Q, seed=3)]
            frames += [sim.step(JointCommand(0.0, Q)) for _ in range(30)]
            return [
                np.concatenate(
                    [f.extras[PLATFORM_RPY_KEY], f.extras["fsr_adc"], f.joint_positions_rad]
                )
                for f in frames
            ]

    for a, b in zip(run(), run(), strict=True):
        np.testing.assert_array_equal(a, b)


def test_platform_motions_are_validated_and_smooth() -> None:
    with pytest.raises(ConfigError):
        TiltMotion(pitch_rad=math.radians(11.0))
    with pytest.raises(ConfigError):
        RockMotion(roll_amplitude_rad=math.radians(-10.5))
    with pytest.raises(ConfigError):  # a pivot this low lets a tilted corner hit the floor
        Platform("low", (0.0, 0.0, 0.05), (0.7, 0.7, 0.02), TiltMotion())
    with pytest.raises(ConfigError):
        Scene("bad", start_height_m=-0.1)
    tilt = TiltMotion(roll_rad=0.1, pitch_rad=-0.1, start_s=1.0, ramp_s=2.0)
    assert tilt.state(0.5) == ((0.0, 0.0), (0.0, 0.0))
    assert tilt.state(9.0)[0] == pytest.approx((0.1, -0.1))
    # The rates are the derivatives of the angles.
    for motion in (tilt, RockMotion(0.05, 0.1, 0.3, 0.7, 0.5, 1.0)):
        for t in np.linspace(0.0, 5.0, 23):
            h = 1e-6
            (r1, p1), _ = motion.state(t - h)
            (r2, p2), _ = motion.state(t + h)
            _, (dr, dp) = motion.state(t)
            assert dr == pytest.approx((r2 - r1) / (2 * h), abs=1e-5)
            assert dp == pytest.approx((p2 - p1) / (2 * h), abs=1e-5)
