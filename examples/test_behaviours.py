"""Behaviour tests as a user writes them: one robot, the console's API, nothing else.

Run them with ``pytest examples/`` (the plugin starts robot-core + sim + server for them), or
against a running robot with ``pytest examples/ --hexapod-url http://robot:8000`` (the tests
that drop boxes or need a particular scene then skip). Times are on the robot's clock (its
states' stamps), which the simulator runs slower than real time on a loaded machine.
"""

from __future__ import annotations

import math

import pytest

from hexapod.client import GoalOutcome, Robot


def _story(robot: Robot) -> str:
    """robot-core's last events, for a failure message (a respawn, a stuck cue, a refusal)."""
    return "; ".join(f"{e['kind']}: {e['text']}" for e in robot.recent_events()[-6:])


def _truth_xy(robot: Robot) -> tuple[float, float]:
    truth = robot.state().pose_truth
    if truth is None:
        pytest.skip("this robot reports no ground truth (not a simulator)")
    return truth.x_m, truth.y_m


@pytest.mark.hexapod(scene="empty", fresh=True)
def test_reaches_a_goal(robot: Robot) -> None:
    result = robot.goal(1.0, 0.3, tolerance_m=0.2).wait(timeout_s=60)
    assert result.outcome is GoalOutcome.REACHED, f"{result.reason} ({_story(robot)})"
    assert math.dist(_truth_xy(robot), (1.0, 0.3)) <= 0.25


@pytest.mark.hexapod(scene="empty", fresh=True)
@pytest.mark.xfail(
    strict=False,
    reason="known intermittent failure (issue 13), measured 2026-12-22: in 2 of 3 full-suite "
    "runs the robot, in mode 5 with this box on the straight line to its goal, walked 30 s "
    "and moved 1-2 cm, so the stuck recovery respawned it and cancelled the goal; alone it "
    "passed 9 of 9. Cause not found; a guess, now mended but not confirmed: the symmetric box "
    "let the route swap between the left and right detours (route commitment, "
    "navigation.keep_route_within, since 2026-12-22: 3 of 3 alone after it). Not strict: "
    "it passes more often than not",
)
def test_detours_around_a_dropped_box(robot: Robot) -> None:
    # 1.1 m ahead: beyond the depth camera's blind near field (0.8 m), so it is seen at once.
    robot.sim.drop_box(1.1, 0.0, size_m=0.3, height_m=0.3, name="in-the-way")
    result = robot.goal(1.9, 0.0, tolerance_m=0.2).wait(timeout_s=90)
    changes = result.nav.route_changes if result.nav is not None else "?"
    assert result.outcome is GoalOutcome.REACHED, (
        f"{result.reason} ({_story(robot)}; {changes} route changes)"
    )
    assert result.nav is not None
    widest_m = max(abs(y) for _x, y in result.nav.trail_xy_m)
    assert widest_m >= 0.25, f"walked straight through the box (|y| ≤ {widest_m:.2f} m)"


@pytest.mark.hexapod(scene="table", camera=False)
def test_stops_at_the_table_edge_in_mode_3(robot: Robot) -> None:
    robot.mode(3)
    robot.teleop(forward_m_s=0.12, for_s=8.0)
    stopped = robot.wait_for(lambda s: s.mode_status.startswith("stopped"), 10.0, "a stop")
    assert "no_ground" in {e["kind"] for e in robot.recent_events()}
    assert not stopped.fallen
    assert stopped.pose_truth is None or stopped.pose_truth.z_m > 0.5, "fell off the table"


@pytest.mark.hexapod(camera=False)
def test_estop_freezes_within_one_tick(robot: Robot) -> None:
    robot.mode(1)
    with robot.events() as frames:
        robot.teleop(forward_m_s=0.12, for_s=1.0, stop=False)
        robot.estop()
        states = [f.state for f in frames.states(for_s=1.0)]
    latched = [s for s in states if s.estop]
    assert len(latched) >= 10, "the e-stop was not seen latched"
    first = latched[0]
    assert first.command.forward_m_s == 0.0
    for later in latched[1:]:  # from the first latched tick on, the joints hold their targets
        assert later.joint_targets_rad == first.joint_targets_rad, later.tick - first.tick


@pytest.mark.hexapod(camera=False)
def test_deadman_stops_within_0_6_s(robot: Robot) -> None:
    robot.mode(1)
    with robot.events() as frames:
        run = robot.teleop(forward_m_s=0.12, for_s=1.0, ttl_s=0.5, stop=False)
        states = [f.state for f in frames.states(for_s=1.5)]
    stopped = next(s for s in states if s.deadman_tripped and s.command.forward_m_s == 0.0)
    assert stopped.stamp_s - run.last_sent_robot_s <= 0.6
