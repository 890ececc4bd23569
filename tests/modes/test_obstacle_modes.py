"""Modes 2 and 4: walk ahead, hand over to mode 4 on an obstacle, back to mode 2 when clear."""

from __future__ import annotations

import numpy as np

from robot_core.config import ObstacleCheckConfig, RobotConfig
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
    hold_s = RobotConfig().obstacle_check.clear_hold_s
    m.press(int(Mode.OBSTACLE_CHECK))
    world.blocked = True
    out = m.step(ModeInputs(0.0, None, world=world))
    assert m.mode is Mode.OBSTACLE_STOP and out.twist.is_zero() and out.immediate
    assert out.events and out.events[0][0] == "obstacle"
    for _ in range(10):  # stays stopped while the obstacle is there
        out = m.step(ModeInputs(0.0, None, world=world))
        assert m.mode is Mode.OBSTACLE_STOP and out.twist.is_zero()
    world.blocked = False
    m.step(ModeInputs(1.0, None, world=world))
    assert m.mode is Mode.OBSTACLE_STOP  # clear, but not for long enough yet
    out = m.step(ModeInputs(1.0 + hold_s, None, world=world))
    assert m.mode is Mode.OBSTACLE_CHECK and out.events[0][0] == "clear"
    out = m.step(ModeInputs(1.0 + hold_s, None, world=world))
    assert out.twist.forward_m_s > 0


class ObstacleAt:
    """A world with one obstacle straight ahead at ``distance_m`` (None: nothing there)."""

    version = 1

    def __init__(self, distance_m: float | None) -> None:
        self.distance_m = distance_m

    def planning_map(self) -> np.ndarray:
        return np.zeros((200, 200), dtype=np.uint8)

    def obstacle_ahead(self, pose: Pose2, corridor: CorridorConfig) -> bool:
        d = self.distance_m
        return d is not None and corridor.start_m <= d - pose.x_m <= corridor.distance_m


def hand_overs(config: RobotConfig, distances: list[float | None], dt_s: float) -> list[str]:
    """The mode-switch events while the obstacle's distance follows ``distances`` per tick."""
    m = ModeMachine(default_behaviours(config, has_depth_camera=True))
    m.press(int(Mode.OBSTACLE_CHECK))
    world = ObstacleAt(None)
    kinds = []
    for i, d in enumerate(distances):
        world.distance_m = d
        out = m.step(ModeInputs(i * dt_s, None, world=world))
        kinds += [kind for kind, _ in out.events]
    return kinds


def test_an_obstacle_flickering_at_the_corridor_end_gives_one_hand_over() -> None:
    # The map cell of an obstacle at the corridor's end comes and goes (thesis-like noise):
    # 6 s at 40 Hz, seen on every third tick only.
    dt = 0.025
    edge = RobotConfig().obstacle_check.corridor.distance_m - 0.02
    flicker: list[float | None] = [edge if i % 3 == 0 else None for i in range(240)]
    assert hand_overs(RobotConfig(), flicker, dt) == ["obstacle"]
    # Control: without the hysteresis the same input flaps between the modes.
    no_hysteresis = RobotConfig(
        obstacle_check=ObstacleCheckConfig(clear_margin_m=0.0, clear_hold_s=0.0)
    )
    assert hand_overs(no_hysteresis, flicker, dt).count("obstacle") >= 20


def test_mode_4_waits_for_the_corridor_plus_margin_to_be_clear() -> None:
    config = RobotConfig()
    check = config.obstacle_check
    inside_margin = check.corridor.distance_m + check.clear_margin_m / 2
    # Stopped at 1.05 m; the obstacle then seems to stand a bit farther (still within the
    # margin): the robot stays stopped however long that lasts.
    ticks: list[float | None] = [check.corridor.distance_m - 0.05] + [inside_margin] * 200
    assert hand_overs(config, ticks, 0.025) == ["obstacle"]
    # Beyond the margin for long enough: one hand-back.
    beyond = check.corridor.distance_m + check.clear_margin_m + 0.1
    ticks = ticks[:1] + [beyond] * 200
    assert hand_overs(config, ticks, 0.025) == ["obstacle", "clear"]


def test_a_break_in_the_clear_time_restarts_the_wait() -> None:
    config = RobotConfig()
    hold_ticks = round(config.obstacle_check.clear_hold_s / 0.025)
    near = config.obstacle_check.corridor.distance_m - 0.05
    # Clear for just under the hold time, seen once more, then clear again for just under.
    ticks: list[float | None] = [near] + [None] * (hold_ticks - 2) + [near]
    ticks += [None] * (hold_ticks - 2)
    assert hand_overs(config, ticks, 0.025) == ["obstacle"]
    assert hand_overs(config, [*ticks, None, None, None], 0.025) == ["obstacle", "clear"]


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
