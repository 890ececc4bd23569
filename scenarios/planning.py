"""Complete planning tests (thesis 4.3): mode 5 from the start to a goal, on the camera's map.

- ``planning-open``: nothing between start and goal.
- ``planning-static``: a box between them.
- ``planning-dynamic``: a box dropped in front of the robot 5 s after the start.
- ``planning-unreachable``: the robot stands in a walled pen; a goal outside it gets "no path"
  within one planning cycle and the robot stays put; the pen's gate is then removed and it goes.

Everything goes through the same commands the console sends (mode, goal, sim box), with the
depth camera, mapping, D* Lite and the follower running in robot-core as in the demo.
Scored on the simulator's ground truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from robot_core.messages import GoalCommand, ModeCommand, SimBoxCommand
from robot_core.navigation import NavState
from robot_core.runtime.core import RobotCore
from scenarios.ground_truth_map import shortest_length_m
from scenarios.harness import Driver, Recorder, simulated_robot
from scenarios.registry import (
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    at_most,
    scenario,
)
from sim.scenes import Box, get_scene
from sim.terrain import planning_box

GOAL_TOLERANCE_M = 0.2
LENGTH_RATIO_LIMIT = 1.3
TIMEOUT_S = 90.0


@dataclass
class Run:
    """Samples of one planning run."""

    rec: Recorder = field(default_factory=Recorder)
    planned_paths: list[tuple[tuple[float, float], ...]] = field(default_factory=list)
    states: list[str] = field(default_factory=list)

    def sample(self, core: RobotCore) -> None:
        path = core.navigator.path_xy
        if path and (not self.planned_paths or self.planned_paths[-1] != path):
            self.planned_paths.append(path)
        self.states.append(core.navigator.state.value)


def _walk_to_goal(
    core: RobotCore,
    driver: Driver,
    run: Run,
    goal: tuple[float, float],
    timeout_s: float,
    on_tick: object = None,
) -> bool:
    ticks = round(timeout_s / core.config.gait.period_s)
    for _ in range(ticks):
        if callable(on_tick):
            on_tick(core)
        driver.idle()
        run.sample(core)
        if core.navigator.state is NavState.GOAL_REACHED:
            return True
    return False


def _start(core: RobotCore, driver: Driver, goal: tuple[float, float]) -> None:
    core.submit(ModeCommand(mode=5))
    for _ in range(8):  # a few camera frames before the goal: the map sees the start area
        driver.idle()
    core.submit(GoalCommand(x_m=goal[0], y_m=goal[1]))


def _score(
    name: str,
    run: Run,
    boxes: tuple[Box, ...],
    goal: tuple[float, float],
    reached: bool,
    extra: dict[str, object],
    extra_criteria: tuple[Criterion, ...] = (),
) -> ScenarioResult:
    truth = np.array(run.rec.truth_xyz)[:, :2]
    walked = float(np.sum(np.linalg.norm(np.diff(truth, axis=0), axis=1)))
    start = (float(truth[0, 0]), float(truth[0, 1]))
    shortest = shortest_length_m(boxes, start, goal)
    final_error = float(np.linalg.norm(truth[-1] - np.array(goal)))
    ratio = walked / shortest if math.isfinite(shortest) and shortest > 0 else math.inf
    metrics = {
        "goal_xy_m": goal,
        "reached": reached,
        "final_distance_to_goal_m": round(final_error, 3),
        "walked_length_m": round(walked, 3),
        "shortest_collision_free_length_m": round(shortest, 3),
        "length_ratio": round(ratio, 3),
        "collisions": sorted(run.rec.collisions),
        "replans": extra.pop("replans", None),
        "route_changes": extra.pop("route_changes", None),
        "sim_seconds": round(run.rec.t_s[-1] - run.rec.t_s[0], 2),
        **extra,
    }
    criteria = (
        at_most("goal reached within 0.2 m", final_error, GOAL_TOLERANCE_M, "m"),
        Criterion(
            "zero collisions",
            not run.rec.collisions and not run.rec.fallen,
            f"non-foot contacts: {sorted(run.rec.collisions) or 'none'}",
        ),
        at_most("walked ≤ 1.3 × shortest collision-free length", ratio, LENGTH_RATIO_LIMIT, "×"),
        *extra_criteria,
    )
    return ScenarioResult(name, metrics, criteria)


def _plot(
    path: Path | None, core: RobotCore, run: Run, goal: tuple[float, float], title: str
) -> None:
    if path is None:
        return
    from scenarios.plotting import plot_planning_run

    plot_planning_run(
        path, core, run.planned_paths, np.array(run.rec.truth_xyz)[:, :2], goal, title
    )


def _planning_scenario(
    name: str,
    scene: str,
    goal: tuple[float, float],
    options: ScenarioOptions,
    drop_box: bool = False,
) -> ScenarioResult:
    run = Run()
    dropped: list[Box] = []
    with simulated_robot(
        scene, options.seed, camera=True, ideal_sensors=options.ideal_sensors
    ) as core:
        driver = Driver(core, run.rec)
        run.rec.add(core.state)
        _start(core, driver, goal)
        t_goal = core.now_s

        def maybe_drop(c: RobotCore) -> None:
            if drop_box and not dropped and c.now_s - t_goal >= 5.0:
                # 1.3 m ahead of the robot, on its way: beyond the camera's blind near field.
                p = c.state.pose_truth
                assert p is not None
                x = p.x_m + 1.3 * math.cos(p.yaw_rad)
                y = p.y_m + 1.3 * math.sin(p.yaw_rad)
                box = planning_box("dropped", x, y, 0.4, 0.6)
                c.submit(
                    SimBoxCommand(
                        action="add", name=box.name, center_m=box.center_m, size_m=box.size_m
                    )
                )
                dropped.append(box)

        reached = _walk_to_goal(core, driver, run, goal, TIMEOUT_S, maybe_drop)
        driver.for_seconds(0.5)
        nav = core.navigator
        extra: dict[str, object] = {"replans": nav.replans, "route_changes": nav.route_changes}
        if drop_box:
            extra["box_dropped_at_xy_m"] = dropped[0].center_m[:2] if dropped else None
        _plot(options.plot_path, core, run, goal, name)
    boxes = (*get_scene(scene).boxes, *dropped)
    more: tuple[Criterion, ...] = ()
    if drop_box:
        more = (
            at_least(
                "at least one replan that changes the route", float(nav.route_changes), 1.0, ""
            ),
        )
    return _score(name, run, boxes, goal, reached, extra, more)


@scenario("planning-open", "mode 5 to a goal with nothing in between (thesis 4.3, test 1)")
def planning_open(options: ScenarioOptions) -> ScenarioResult:
    return _planning_scenario("planning-open", "planning-open", (2.5, 0.8), options)


@scenario("planning-static", "mode 5 around a box between start and goal (thesis 4.3, test 2)")
def planning_static(options: ScenarioOptions) -> ScenarioResult:
    return _planning_scenario("planning-static", "planning-static", (2.8, 0.0), options)


@scenario("planning-dynamic", "mode 5 with a box dropped in front of the robot after 5 s (test 3)")
def planning_dynamic(options: ScenarioOptions) -> ScenarioResult:
    return _planning_scenario(
        "planning-dynamic", "planning-open", (3.0, 0.0), options, drop_box=True
    )


@scenario(
    "planning-unreachable", "goal walled off: 'no path' within one cycle, stop; gate removed: go"
)
def planning_unreachable(options: ScenarioOptions) -> ScenarioResult:
    goal = (2.2, 0.0)
    run = Run()
    with simulated_robot(
        "planning-pen", options.seed, camera=True, ideal_sensors=options.ideal_sensors
    ) as core:
        driver = Driver(core, run.rec)
        run.rec.add(core.state)
        # Look around once (mode 1, in place) so the map holds the whole pen.
        turn_rate = 0.5
        driver.for_seconds(2 * math.pi / turn_rate, yaw_rate=turn_rate)
        driver.for_seconds(1.0)
        core.submit(ModeCommand(mode=5))
        core.submit(GoalCommand(x_m=goal[0], y_m=goal[1]))
        t_goal = core.now_s
        no_path_at = None
        for _ in range(round(2.0 / core.config.gait.period_s)):
            driver.idle()
            run.sample(core)
            reported = core.navigator.state in (NavState.NO_PATH, NavState.RECOVERING)
            if reported and no_path_at is None:
                no_path_at = core.now_s
        truth_before = core.state.pose_truth
        stopped = core.state.command.forward_m_s <= 0.0  # recovery turns in place, backs off
        cycle_s = 1.0 / core.navigator.config.replan_rate_hz
        # Open the gate, as the console's "remove box" tool does.
        core.submit(SimBoxCommand(action="remove", name="gate"))
        reached = _walk_to_goal(core, driver, run, goal, TIMEOUT_S)
        driver.for_seconds(0.5)
        _plot(options.plot_path, core, run, goal, "planning-unreachable")
        nav = core.navigator
        extra: dict[str, object] = {"replans": nav.replans, "route_changes": nav.route_changes}
    latency = (no_path_at - t_goal) if no_path_at is not None else math.inf
    assert truth_before is not None
    extra["no_path_after_s"] = round(latency, 3)
    extra["planning_cycle_s"] = cycle_s
    boxes = tuple(b for b in get_scene("planning-pen").boxes if b.name != "gate")
    more = (
        at_most("'no path' within one planning cycle", latency, cycle_s + 0.025 + 1e-9, "s"),
        Criterion(
            "robot stopped while there was no path", stopped, f"forward command 0: {stopped}"
        ),
    )
    return _score("planning-unreachable", run, boxes, goal, reached, extra, more)
