"""Navigator on synthetic planning maps, with a kinematic robot that does what it is told."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from robot_core.errors import InvalidCommand
from robot_core.mapping import PLANNING_GRID, PlanCell
from robot_core.navigation import Navigator, NavState
from robot_core.odometry import Pose2, integrate

DT = 0.025
START = Pose2()


def empty_map() -> np.ndarray:
    return np.full(PLANNING_GRID.shape, PlanCell.FREE, dtype=np.uint8)


def block(plan: np.ndarray, x0: float, x1: float, y0: float, y1: float, margin: int = 3) -> None:
    """Mark the world rectangle as obstacle, with the planning margin around it."""
    (a, b), _ = PLANNING_GRID.world_to_cell([[x0, y0], [x1, y1]])
    plan[a[0] - margin : b[0] + 1 + margin, a[1] - margin : b[1] + 1 + margin] = PlanCell.MARGIN
    plan[a[0] : b[0] + 1, a[1] : b[1] + 1] = PlanCell.OBSTACLE


def drive(
    nav: Navigator,
    plan: np.ndarray,
    seconds: float,
    pose: Pose2 = START,
    version: int = 1,
    on_tick=None,
) -> tuple[Pose2, list[Pose2]]:
    t = 0.0
    poses = [pose]
    for _ in range(round(seconds / DT)):
        if on_tick is not None:
            plan, version = on_tick(t, pose, plan, version)
        out = nav.step(t, pose, plan, version)
        pose = integrate(pose, out.forward_m_s * DT, 0.0, out.yaw_rate_rad_s * DT)
        poses.append(pose)
        t += DT
        if nav.state is NavState.GOAL_REACHED:
            break
    return pose, poses


def path_length(poses: list[Pose2]) -> float:
    return sum(math.hypot(b.x_m - a.x_m, b.y_m - a.y_m) for a, b in itertools.pairwise(poses))


def test_open_floor_goal_is_reached_nearly_straight() -> None:
    nav = Navigator()
    plan = empty_map()
    nav.set_goal(2.0, 1.0, plan)
    pose, poses = drive(nav, plan, 60.0)
    assert nav.state is NavState.GOAL_REACHED
    assert math.hypot(pose.x_m - 2.0, pose.y_m - 1.0) <= 0.2
    # Any-angle paths: no 45° staircase, the walk is close to the straight line.
    assert path_length(poses) <= 1.15 * math.hypot(2.0, 1.0)


def test_box_between_start_and_goal_is_walked_around() -> None:
    nav = Navigator()
    plan = empty_map()
    block(plan, 0.8, 1.2, -0.3, 0.3)
    nav.set_goal(2.0, 0.0, plan)
    _pose, poses = drive(nav, plan, 90.0)
    assert nav.state is NavState.GOAL_REACHED
    blocked = plan == PlanCell.OBSTACLE
    cells, _ = PLANNING_GRID.world_to_cell([[p.x_m, p.y_m] for p in poses])
    assert not blocked[cells[:, 0], cells[:, 1]].any()


def test_goal_outside_map_or_in_obstacle_is_refused_and_goal_kept() -> None:
    nav = Navigator()
    plan = empty_map()
    block(plan, 1.0, 1.2, 1.0, 1.2)
    nav.set_goal(0.5, 0.5, plan)
    with pytest.raises(InvalidCommand, match="outside the map"):
        nav.set_goal(50.0, 0.0, plan)
    with pytest.raises(InvalidCommand, match="inside an obstacle"):
        nav.set_goal(1.1, 1.1, plan)
    with pytest.raises(InvalidCommand, match="finite"):
        nav.set_goal(math.nan, 0.0, plan)
    assert nav.goal_xy == (0.5, 0.5)


def test_walled_off_goal_reports_no_path_in_one_cycle_then_goes_when_opened() -> None:
    nav = Navigator()
    plan = empty_map()
    # A closed ring of wall around the goal at (2, 0).
    block(plan, 1.5, 2.5, 0.5, 0.6, margin=0)
    block(plan, 1.5, 2.5, -0.6, -0.5, margin=0)
    block(plan, 1.5, 1.6, -0.6, 0.6, margin=0)
    block(plan, 2.4, 2.5, -0.6, 0.6, margin=0)
    nav.set_goal(2.0, 0.0, plan)
    out = nav.step(0.0, Pose2(), plan, 1)
    # "No path" at once, and recovery starts: turn in place (no forward motion) to look.
    assert out.state is NavState.RECOVERING and out.detail.startswith("no path:")
    assert out.forward_m_s == 0.0
    opened = empty_map()
    _pose, _ = drive(nav, opened, 60.0, version=2)
    assert nav.state is NavState.GOAL_REACHED


def test_obstacle_appearing_on_the_route_changes_it() -> None:
    nav = Navigator()
    nav.set_goal(3.0, 0.0, empty_map())

    def drop_box(t: float, pose: Pose2, plan: np.ndarray, version: int):
        if t >= 2.0 and version == 1:
            plan = plan.copy()
            block(plan, pose.x_m + 0.8, pose.x_m + 1.1, -0.25, 0.25)
            return plan, 2
        return plan, version

    _pose, poses = drive(nav, empty_map(), 120.0, on_tick=drop_box)
    assert nav.state is NavState.GOAL_REACHED
    assert nav.route_changes >= 1
    assert max(abs(p.y_m) for p in poses) > 0.3  # it went around


def test_replans_at_most_at_the_configured_rate() -> None:
    nav = Navigator()
    plan = empty_map()
    nav.set_goal(2.0, 0.0, plan)
    for i in range(40):  # 1 s with a new map version every tick
        nav.step(i * DT, Pose2(), plan, i + 1)
    assert nav.replans <= 1.0 * nav.config.replan_rate_hz + 1


class LatePort:
    """A plan port that answers only when the test says so (a worker that is still busy)."""

    def __init__(self) -> None:
        from robot_core.navigation.path_planner import PathPlannerCore

        self.core = PathPlannerCore()
        self.jobs: list = []
        self.answer = None
        self.seq = 0

    def submit(self, job) -> int:
        self.seq += 1
        self.jobs.append((self.seq, job))
        return self.seq

    def latest(self):
        return self.answer

    def answer_job(self, index: int) -> None:
        from robot_core.navigation.path_planner import _Answer

        seq, job = self.jobs[index]
        self.answer = _Answer(seq, self.core.handle(job))


def test_a_late_answer_is_applied_once_and_one_for_an_old_goal_is_ignored() -> None:
    port = LatePort()
    nav = Navigator(port=port)
    plan = empty_map()
    nav.set_goal(2.0, 0.0, plan)
    out = nav.step(0.0, START, plan, 1)
    assert out.state is NavState.PLANNING and out.forward_m_s == 0.0  # no answer yet
    assert len(port.jobs) == 1
    port.answer_job(0)
    nav.step(DT, START, plan, 1)
    assert nav.state is NavState.FOLLOWING and nav.path_xy[-1] == (2.0, 0.0)
    assert nav.replans == 1
    nav.step(2 * DT, START, plan, 1)
    assert nav.replans == 1  # the same answer is not applied twice
    # A new goal; the worker then answers a request made for the old one: ignored.
    nav.set_goal(0.0, 2.0, plan)
    nav.step(1.0, START, plan, 1)
    port.jobs.append((99, port.jobs[0][1]))  # an answer for the first goal arrives late
    port.answer_job(-1)
    nav.step(1.0 + DT, START, plan, 1)
    assert nav.path_xy == () and nav.state is NavState.PLANNING and nav.replans == 1
    port.answer_job(1)  # the answer for the new goal
    nav.step(1.0 + 2 * DT, START, plan, 1)
    assert nav.path_xy[-1] == (0.0, 2.0) and nav.replans == 2


def test_goal_in_a_margin_is_accepted_and_ends_at_the_nearest_free_cell_saying_so() -> None:
    nav = Navigator()
    plan = empty_map()
    block(plan, 1.5, 1.7, -0.1, 0.1)  # obstacle x 1.5–1.7 m, margin 3 cells to x = 1.2 m
    nav.set_goal(1.3, 0.0, plan)  # in the margin, 0.2 m in front of the box: accepted
    pose, _ = drive(nav, plan, 30.0)
    assert nav.state is NavState.GOAL_REACHED
    d = math.hypot(pose.x_m - 1.3, pose.y_m)
    assert 0.05 < d <= 0.3 + 0.1  # within the tolerance (+ the follower's goal radius)
    assert nav.detail.startswith(f"stopped {d:.2f} m from the goal: the goal is inside the margin")
    ((ix, iy),), _ = PLANNING_GRID.world_to_cell([[pose.x_m, pose.y_m]])
    assert plan[int(ix), int(iy)] == PlanCell.FREE


def test_goal_deeper_than_the_tolerance_says_why_there_is_no_path() -> None:
    nav = Navigator()
    plan = empty_map()
    block(plan, 1.5, 1.7, -0.1, 0.1, margin=6)
    nav.set_goal(1.0, 0.0, plan, tolerance_m=0.1)  # control: the free floor is 0.1+ m away
    drive(nav, plan, 1.0)
    assert nav.state is NavState.RECOVERING
    assert "no free cell lies within 0.10 m" in nav.detail
    nav.set_goal(1.0, 0.0, plan, tolerance_m=0.5)
    drive(nav, plan, 1.0)
    assert nav.state is not NavState.NO_PATH
    with pytest.raises(InvalidCommand, match="tolerance_m"):
        nav.set_goal(1.0, 0.0, plan, tolerance_m=-1.0)


def test_goal_in_unknown_space_is_accepted() -> None:
    nav = Navigator()
    plan = np.full(PLANNING_GRID.shape, PlanCell.UNKNOWN, dtype=np.uint8)
    nav.set_goal(1.5, 0.5, plan)
    pose, _ = drive(nav, plan, 30.0)
    assert nav.state is NavState.GOAL_REACHED and math.hypot(pose.x_m - 1.5, pose.y_m - 0.5) < 0.15


def _walled_goal_plan() -> np.ndarray:
    plan = empty_map()
    block(plan, 1.5, 2.5, 0.5, 0.6, margin=0)
    block(plan, 1.5, 2.5, -0.6, -0.5, margin=0)
    block(plan, 1.5, 1.6, -0.6, 0.6, margin=0)
    block(plan, 2.4, 2.5, -0.6, 0.6, margin=0)
    return plan


def _until_no_path(nav: Navigator, plan: np.ndarray, pose: Pose2) -> tuple[Pose2, list, float]:
    states: list[NavState] = []
    yaw_total = 0.0
    t = 0.0
    for _ in range(round(40.0 / DT)):
        out = nav.step(t, pose, plan, 1)
        states.append(out.state)
        yaw_total += abs(out.yaw_rate_rad_s) * DT
        pose = integrate(pose, out.forward_m_s * DT, 0.0, out.yaw_rate_rad_s * DT)
        t += DT
        if out.state is NavState.NO_PATH:
            break
    return pose, states, yaw_total


def test_recovery_turns_replans_then_no_path_stands_with_events_without_a_step_back() -> None:
    """On a free cell the robot turns to look and replans; it does not step back (that only
    moves a robot with nowhere to go: planning-unreachable's robot must stand still)."""
    nav = Navigator()
    plan = _walled_goal_plan()
    nav.set_goal(2.0, 0.0, plan)
    pose, states, yaw_total = _until_no_path(nav, plan, START)
    assert NavState.RECOVERING in states and states[-1] is NavState.NO_PATH
    assert yaw_total >= 2 * math.pi - 0.1  # a full look around
    assert math.hypot(pose.x_m, pose.y_m) <= 1e-6  # turned in place, no step back
    assert nav.detail.endswith("(after turning to look)")
    events = list(nav.events)
    assert [e for e in events if "turn in place" in e] and not [
        e for e in events if "back off" in e
    ]
    assert [e for e in events if e.endswith("replan")]


def test_recovery_backs_off_a_step_where_the_inflation_boxes_the_robot_in() -> None:
    # control for the test above: the same walled goal, the robot standing in a margin
    nav = Navigator()
    plan = _walled_goal_plan()
    block(plan, -0.5, -0.4, -0.5, 0.5, margin=4)  # a wall behind it whose margin covers (0, 0)
    (cell,), _ = PLANNING_GRID.world_to_cell([[0.0, 0.0]])
    assert plan[cell[0], cell[1]] == PlanCell.MARGIN
    nav.set_goal(2.0, 0.0, plan)
    pose, states, yaw_total = _until_no_path(nav, plan, START)
    assert NavState.RECOVERING in states and states[-1] is NavState.NO_PATH
    assert yaw_total >= 2 * math.pi - 0.1
    assert math.hypot(pose.x_m, pose.y_m) >= 0.14  # backed off a step
    assert "after turning to look and backing off" in nav.detail
    assert [e for e in list(nav.events) if "back off" in e]


def _swapping_detours(t: float, pose: Pose2, plan: np.ndarray, version: int):
    """A box square across the route whose left and right detours swap as the cheaper one at
    every new map (a patch of inflation cost over one detour, then over the other, every
    0.3 s): the costmap filling in as the robot turns to look at one side, then the other."""
    flip = int(t / 0.3) % 2
    if version == flip + 1:
        return plan, version
    fresh = empty_map()
    block(fresh, 0.9, 1.2, -0.15, 0.15)
    (a, b), _ = PLANNING_GRID.world_to_cell(
        [[0.6, 0.3], [1.5, 0.9]] if flip else [[0.6, -0.9], [1.5, -0.3]]
    )
    patch = fresh[a[0] : b[0] + 1, a[1] : b[1] + 1]
    patch[patch == PlanCell.FREE] = 60  # costly, not lethal
    return fresh, flip + 1


def test_route_commitment_keeps_one_detour_when_two_near_equal_ones_swap() -> None:
    nav = Navigator()
    nav.set_goal(2.0, 0.0, empty_map())
    _pose, poses = drive(nav, empty_map(), 60.0, on_tick=_swapping_detours)
    assert nav.state is NavState.GOAL_REACHED
    # One change: off the straight line when the box first shows (the start's map is empty).
    assert nav.route_changes == 1 and nav.routes_kept >= 5
    sides = {math.copysign(1.0, p.y_m) for p in poses if 0.9 <= p.x_m <= 1.2}
    assert len(sides) == 1  # it went round one side
    assert path_length(poses) < 3.0


def test_without_commitment_the_swapping_detours_turn_the_robot_back_and_forth() -> None:
    """The control: the same maps with every new route taken."""
    from dataclasses import replace

    from robot_core.config import NavigationConfig

    nav = Navigator(replace(NavigationConfig(), keep_route_within=0.0))
    nav.set_goal(2.0, 0.0, empty_map())
    drive(nav, empty_map(), 20.0, on_tick=_swapping_detours)
    assert nav.route_changes >= 5 and nav.routes_kept == 0


def test_a_blocked_route_is_left_even_within_the_commitment() -> None:
    nav = Navigator()
    nav.set_goal(3.0, 0.0, empty_map())
    blocked_at: list[float] = []

    def box_on_the_route(t: float, pose: Pose2, plan: np.ndarray, version: int):
        if t >= 2.0 and version == 1:
            blocked_at.append(t)
            plan = plan.copy()
            block(plan, pose.x_m + 0.8, pose.x_m + 1.1, -0.25, 0.25)
            return plan, 2
        return plan, version

    _pose, poses = drive(nav, empty_map(), 120.0, on_tick=box_on_the_route)
    assert nav.state is NavState.GOAL_REACHED and nav.route_changes >= 1
    assert max(abs(p.y_m) for p in poses) > 0.3


def test_resample_splits_each_segment_into_equal_parts_with_its_end_points() -> None:
    from robot_core.navigation.navigator import _resample

    path = ((0.0, 0.0), (1.0, 0.0), (1.0, 0.25), (1.0, 0.25))
    expected = [(0, 0), (0.25, 0), (0.5, 0), (0.75, 0), (1, 0), (1, 0.25), (1, 0.25)]
    assert np.allclose(_resample(path, 0.3), expected)
    assert _resample((), 0.3).shape == (0, 2)
    assert np.allclose(_resample(((2.0, 1.0),), 0.3), [(2.0, 1.0)])
