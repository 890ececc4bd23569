"""Missions through the client against a real stack (robot-core + sim with its camera): a
refused waypoint, a looping mission watched lap by lap and cancelled (async twin), a plain
goal replacing a mission. The completed mission is examples/test_scripts.py's."""

from __future__ import annotations

import asyncio
import math

import pytest

from hexapod.client import MissionOutcome, MissionProgress, Refused, Robot
from hexapod.client.aio import AsyncConsole
from hexapod.stack import Stack

pytestmark = [pytest.mark.processes, pytest.mark.hexapod(scene="empty")]


def test_a_refused_waypoint_is_named_and_nothing_starts(robot: Robot) -> None:
    refusal = r"waypoint 2: goal \(50.00, 0.00\) m is outside the map"
    with pytest.raises(Refused, match=refusal) as caught:
        robot.mission([(0.5, 0.0), (50.0, 0.0)])
    assert caught.value.status == 422
    assert robot.nav().mission_waypoints_xy_m == ()  # nothing was started
    with pytest.raises(Refused, match="at least 2 waypoints"):
        robot.mission([(0.5, 0.0)], loop=True)  # robot-core's own refusal
    handle = robot.mission([(0.3, 0.0)])  # control: a valid one is accepted
    assert handle.progress().waypoints_xy_m in ((), ((0.3, 0.0),))  # (nav is published at 2 Hz)
    handle.cancel()


def test_a_looping_mission_watched_and_cancelled_with_the_async_twin(
    hexapod_stack: Stack, robot: Robot
) -> None:
    start = robot.state().pose_odom
    wps = ((start.x_m + 0.3, start.y_m), (start.x_m + 0.3, start.y_m + 0.25))
    seen: list[MissionProgress] = []

    async def main() -> tuple[MissionOutcome, MissionOutcome, str]:
        async with AsyncConsole(hexapod_stack.url) as console:
            bot = await console.robot(hexapod_stack.robot_id)
            handle = await bot.mission(wps, loop=True)
            lap = await handle.wait(timeout_s=90.0, laps=1, on_progress=seen.append)
            still = await handle.progress()  # a lap done, and still walking
            assert still.active and still.loop and still.laps >= 1, still
            await handle.cancel()
            ended = await handle.wait(timeout_s=10.0, laps=2)
            return lap.outcome, ended.outcome, ended.reason

    lap, ended, reason = asyncio.run(main())
    assert lap is MissionOutcome.COMPLETED
    ours = [p for p in seen if p.waypoints_xy_m == wps]
    assert ours and ours[-1].visited[:2] == (0, 1), ours[-1:]
    assert ours[0].laps == 0 and ours[-1].laps == 1  # watched lap by lap
    assert ended is MissionOutcome.CANCELLED
    assert reason == "mission ended: goal cancelled", reason


def test_a_goal_replaces_the_mission(robot: Robot) -> None:
    here = robot.state().pose_odom
    handle = robot.mission([(here.x_m + 1.0, here.y_m), (here.x_m + 1.0, here.y_m + 1.0)])
    robot.wait_for(lambda s: True, 0.1)
    robot.goal(here.x_m - 0.3, here.y_m)
    result = handle.wait(timeout_s=15.0)
    assert result.outcome is MissionOutcome.CANCELLED, result
    assert "goal set to" in result.reason, result.reason


def test_the_robot_fixture_respawned_the_robot_the_last_test_turned(robot: Robot) -> None:
    """The test before left the robot turned towards a goal behind it (by ≈ 2.3 rad, measured
    before the teardown respawned): the shared stack's next test starts at the start."""
    truth = robot.state().pose_truth
    assert truth is not None
    assert math.hypot(truth.x_m, truth.y_m) < 0.05, truth
    assert abs(truth.yaw_rad) < 0.05, truth


def test_map_the_room_through_the_client_then_stopped(robot: Robot) -> None:
    """On the endless floor the exploration never ends by itself: watched until it walks to a
    frontier, then stopped; waiting says STOPPED with robot-core's last word."""
    from hexapod.client import ExploreOutcome

    handle = robot.explore()
    deadline = robot.state().stamp_s + 40.0
    progress = handle.progress()
    while progress.frontier_goals < 1 and robot.state().stamp_s < deadline:
        robot.wait_for(lambda s: True, 0.5)
        progress = handle.progress()
    assert progress.active and progress.frontier_goals >= 1, progress
    assert robot.nav().goal_xy_m is not None
    handle.stop()
    # wait's timeout counts from the start (up to 40 s ago): 10 s more for the stop to show
    # (CI failure on f61ef40: timeout_s=10 after 14 s of exploring timed out at once)
    elapsed_s = robot.state().stamp_s - handle.tracker.accepted_robot_s
    result = handle.wait(timeout_s=elapsed_s + 10.0)
    assert result.outcome is ExploreOutcome.STOPPED, result
    assert result.reason == "exploration ended: goal cancelled", result.reason
    assert robot.nav().goal_xy_m is None
