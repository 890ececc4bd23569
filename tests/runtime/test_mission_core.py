"""robot-core's goal handling around missions and modes (sim with the camera, ideal sensors)."""

from __future__ import annotations

import math

import pytest

from hexapod.scenarios.harness import simulated_robot
from robot_core.errors import InvalidCommand
from robot_core.messages import GoalCommand, Mode, ModeCommand
from robot_core.navigation import NavState
from robot_core.runtime.core import HOLD_OUTSIDE_PLANNING


def test_a_goal_outside_mode_5_is_kept_with_press_r2_then_walked_in_mode_5() -> None:
    with simulated_robot("empty", 0, camera=True, ideal_sensors=True) as core:
        core.submit(ModeCommand(mode=int(Mode.WALK)))
        core.submit(GoalCommand(x_m=0.6, y_m=0.0))
        for _ in range(4):
            core.tick()
        assert core.navigator.state is NavState.PAUSED
        assert core.navigator.detail == HOLD_OUTSIDE_PLANNING
        core.submit(ModeCommand(mode=int(Mode.PLANNING)))
        for _ in range(8):
            core.tick()
        assert core.navigator.state in (NavState.PLANNING, NavState.FOLLOWING)


def test_a_mission_visits_its_waypoints_in_order_in_truth() -> None:
    waypoints = ((0.5, 0.0), (0.5, 0.5))
    with simulated_robot("empty", 0, camera=True, ideal_sensors=True) as core:
        core.submit(ModeCommand(mode=int(Mode.PLANNING)))
        with pytest.raises(InvalidCommand, match="waypoint 2"):
            core.submit(GoalCommand(waypoints_xy_m=((0.5, 0.0), (50.0, 0.0))))
        core.submit(GoalCommand(waypoints_xy_m=waypoints))
        closest = [math.inf, math.inf]
        for _ in range(round(80.0 / core.config.gait.period_s)):
            core.tick()
            t = core.state.pose_truth
            assert t is not None
            for k, (x, y) in enumerate(waypoints):
                closest[k] = min(closest[k], math.hypot(t.x_m - x, t.y_m - y))
            assert core.mission is not None
            if core.mission.done:
                break
        assert core.mission.done and core.mission.visited == [0, 1]
        assert max(closest) < 0.2, closest
