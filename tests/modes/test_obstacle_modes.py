"""Modes 2 and 4: walk ahead, hand over to mode 4 on an obstacle, back to mode 2 when clear."""

from __future__ import annotations

import numpy as np

from robot_core.config import RobotConfig
from robot_core.messages import Mode
from robot_core.modes import ModeInputs, ModeMachine, default_behaviours
from robot_core.modes.behaviours import CorridorConfig
from robot_core.odometry import Pose2


class FakeWorld:
    """A world model whose corridor check is a switch."""

    version = 1

    def __init__(self) -> None:
        self.blocked = False
        self.asked: list[tuple[Pose2, CorridorConfig]] = []

    def planning_map(self) -> np.ndarray:
        return np.zeros((200, 200), dtype=np.uint8)

    def obstacle_ahead(self, pose: Pose2, corridor: CorridorConfig) -> bool:
        self.asked.append((pose, corridor))
        return self.blocked


def machine() -> ModeMachine:
    return ModeMachine(default_behaviours(RobotConfig(), has_depth_camera=True))


def test_mode_2_walks_forward_and_ignores_teleop() -> None:
    m, world = machine(), FakeWorld()
    m.press(int(Mode.OBSTACLE_CHECK))
    from robot_core.gait import Twist

    out = m.step(ModeInputs(0.0, Twist(0.0, 0.05, 0.3), world=world))
    assert (
        out.twist.forward_m_s > 0 and out.twist.sideways_m_s == 0 and out.twist.yaw_rate_rad_s == 0
    )
    assert m.mode is Mode.OBSTACLE_CHECK


def test_obstacle_switches_to_mode_4_and_clear_way_back_to_mode_2() -> None:
    m, world = machine(), FakeWorld()
    m.press(int(Mode.OBSTACLE_CHECK))
    world.blocked = True
    out = m.step(ModeInputs(0.0, None, world=world))
    assert m.mode is Mode.OBSTACLE_STOP and out.twist.is_zero() and out.immediate
    assert out.events and out.events[0][0] == "obstacle"
    for _ in range(10):  # stays stopped while the obstacle is there
        out = m.step(ModeInputs(0.0, None, world=world))
        assert m.mode is Mode.OBSTACLE_STOP and out.twist.is_zero()
    world.blocked = False
    m.step(ModeInputs(0.0, None, world=world))
    assert m.mode is Mode.OBSTACLE_CHECK
    out = m.step(ModeInputs(0.0, None, world=world))
    assert out.twist.forward_m_s > 0


def test_mode_4_pressed_by_hand_just_stops_and_does_not_start_walking() -> None:
    m, world = machine(), FakeWorld()
    m.press(int(Mode.OBSTACLE_STOP))
    for _ in range(5):
        out = m.step(ModeInputs(0.0, None, world=world))
        assert m.mode is Mode.OBSTACLE_STOP and out.twist.is_zero()


def test_without_a_camera_modes_2_and_5_are_not_available() -> None:
    m = ModeMachine(default_behaviours(RobotConfig(), has_depth_camera=False))
    for mode in (Mode.OBSTACLE_CHECK, Mode.PLANNING):
        assert not m.behaviours[mode].available
        m.press(int(mode))
        assert m.step(ModeInputs(0.0, None)).status.startswith("not available yet")
