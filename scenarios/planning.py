"""Complete planning tests (thesis 4.3): mode 5 from the start to a goal, on the camera's map.

- ``planning-open``: nothing between start and goal.
- ``planning-static``: a box between them.
- ``planning-dynamic``: a box dropped in front of the robot 5 s after the start.
- ``planning-unreachable``: the robot stands in a walled pen; a goal outside it gets "no path"
  within one planning cycle and the robot stays put; the pen's gate is then removed and it goes.

Everything goes through the same commands the console sends (mode, goal, sim box), with the
depth camera, mapping, D* Lite and the follower running in robot-core as in the demo.
Scored on the simulator's ground truth. The length yardstick is a true lower bound
(:mod:`scenarios.reference_path`): the shortest path from the start to where the robot really
ended, around the scene's true boxes grown only by the body's clearance (half the body plate's
width), never the planner's margin; ``walked / reference ≥ 1`` by construction.

Controls: ``planning-open`` without the planner (no goal: the robot must not get there by
itself); ``planning-static`` and ``planning-dynamic`` with a straight-line walker (mode 1 teleop
steering at the goal on odometry, no map) that must hit the box; ``planning-unreachable`` with
the gate open from the start, where "no path" must not be reported and the robot must go.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hexapod.scenarios.harness import Driver, Recorder, base_config, simulated_robot
from hexapod.scenarios.reference_path import lower_bound_length_m
from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    at_most,
    scenario,
)
from hexapod.sim.scenes import Box, get_scene
from hexapod.sim.terrain import planning_box
from robot_core.config import RobotConfig
from robot_core.messages import GoalCommand, ModeCommand, SimBoxCommand
from robot_core.navigation import NavState
from robot_core.runtime.core import RobotCore

GOAL_TOLERANCE_M = 0.2
"""The goal counts as reached when the true body centre ends this close to it."""
FOLLOW_ALLOWANCE = 1.05
"""The walk may be this much longer than the ideal walk (the shortest path at the planner's
margin): the follower's corner cutting, the gait's sway, the stops to turn."""
TIMEOUT_S = 90.0
STILL_WINDOW_S = 5.0
STILL_LIMIT_M = 0.02
"""planning-unreachable: true displacement over the window after "no path"."""
STRAIGHT_GAIN = 1.5
"""Straight-line walker: yaw rate (rad/s) per rad of heading error to the goal."""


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


def body_clearance_m() -> float:
    """The least distance the body centre keeps from anything it does not touch: half the body
    plate's width (legs and feet only add to it)."""
    return RobotConfig().body.width_m / 2


def planner_margin_m() -> float:
    """The clearance the planner keeps from a box's edge: its lethal (inscribed) radius (cells
    whose centre is nearer than that plus half a cell to an obstacle cell's centre are lethal,
    and a box edge lies anywhere in its cell)."""
    return RobotConfig().perception.mapping.inscribed_radius_m


def _score(
    run: Run,
    boxes: tuple[Box, ...],
    goal: tuple[float, float],
    reached: bool,
    extra: dict[str, object],
    extra_criteria: tuple[Criterion, ...] = (),
    learned_at: int = 0,
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    """Score a run. ``learned_at``: the sample from which the planner could know every box
    (a box dropped later): the ideal walk is the walk until then plus the shortest path at the
    planner's margin from there."""
    truth = np.array(run.rec.truth_xyz)[:, :2]
    steps = np.linalg.norm(np.diff(truth, axis=0), axis=1)
    walked = float(np.sum(steps))
    # The walked length taken apart: while the gait translated, and while it only turned or
    # stood (the body's sway in place, which the length counts too).
    moving = np.asarray(run.rec.translating[1 : len(truth)], dtype=bool)
    walked_translating = float(np.sum(steps[moving])) if moving.size == steps.size else math.nan
    start = (float(truth[0, 0]), float(truth[0, 1]))
    end = (float(truth[-1, 0]), float(truth[-1, 1]))
    clearance = body_clearance_m()
    to_end = lower_bound_length_m(boxes, clearance, start, end)
    to_goal = lower_bound_length_m(boxes, clearance, start, goal)
    known = (float(truth[learned_at, 0]), float(truth[learned_at, 1]))
    ideal = float(np.sum(steps[:learned_at])) + lower_bound_length_m(
        boxes, planner_margin_m(), known, end
    )
    final_error = float(np.linalg.norm(truth[-1] - np.array(goal)))
    ratio = walked / to_end if math.isfinite(to_end) and to_end > 0.05 else math.inf
    limit = FOLLOW_ALLOWANCE * ideal / to_end if math.isfinite(ideal) and to_end > 0.05 else 1.0
    metrics: dict[str, object] = {
        "goal_xy_m": goal,
        "goal_tolerance_m": GOAL_TOLERANCE_M,
        "reached": reached,
        "final_distance_to_goal_m": round(final_error, 3),
        "walked_length_m": round(walked, 3),
        "walked_while_translating_m": round(walked_translating, 3),
        "walked_in_place_m": round(walked - walked_translating, 3),
        "body_clearance_m": clearance,
        "lower_bound_to_end_m": round(to_end, 3),
        "lower_bound_to_goal_m": round(to_goal, 3),
        "ideal_at_planner_margin_m": round(ideal, 3),
        "length_ratio": round(ratio, 3),
        "length_ratio_limit": round(limit, 3),
        "collisions": sorted(run.rec.collisions),
        "replans": extra.pop("replans", None),
        "route_changes": extra.pop("route_changes", None),
        "sim_seconds": round(run.rec.t_s[-1] - run.rec.t_s[0], 2),
        **extra,
    }
    criteria = (
        at_most(
            f"goal reached: true end within {GOAL_TOLERANCE_M} m",
            final_error,
            GOAL_TOLERANCE_M,
            "m",
        ),
        Criterion(
            "zero collisions",
            not run.rec.collisions and not run.rec.fallen,
            f"non-foot contacts: {sorted(run.rec.collisions) or 'none'}",
        ),
        at_most(
            f"walked / lower bound (true boxes grown by the body's {clearance:.4g} m) ≤ "
            f"{FOLLOW_ALLOWANCE} × ideal / lower bound (ideal: shortest path at the planner's "
            f"{planner_margin_m():.2g} m margin)",
            ratio,
            limit,
            "×",
        ),
        *extra_criteria,
    )
    return metrics, criteria


def _straight_walk(
    core: RobotCore,
    driver: Driver,
    run: Run,
    goal: tuple[float, float],
    timeout_s: float,
    on_tick: object = None,
) -> bool:
    """The control walker: mode 1 teleop steering straight at the goal on odometry (no map,
    no planner) until within the goal tolerance, a collision, or the timeout."""
    gait = core.config.gait
    for _ in range(round(timeout_s / gait.period_s)):
        if callable(on_tick):
            on_tick(core)
        pose = core.state.pose_odom
        dx, dy = goal[0] - pose.x_m, goal[1] - pose.y_m
        if math.hypot(dx, dy) <= GOAL_TOLERANCE_M / 2:
            return True
        err = math.remainder(math.atan2(dy, dx) - pose.yaw_rad, 2 * math.pi)
        yaw = max(-gait.max_yaw_rate_rad_s, min(gait.max_yaw_rate_rad_s, STRAIGHT_GAIN * err))
        forward = gait.max_forward_m_s * max(0.0, math.cos(err))
        driver.drive(forward=forward, yaw_rate=yaw)
        run.sample(core)
        if run.rec.collisions:
            return False
    return False


def _plot(
    path: Path | None, core: RobotCore, run: Run, goal: tuple[float, float], title: str
) -> None:
    if path is None:
        return
    from hexapod.scenarios.plotting import plot_planning_run

    plot_planning_run(
        path, core, run.planned_paths, np.array(run.rec.truth_xyz)[:, :2], goal, title
    )


def _planning_run(
    scene: str,
    goal: tuple[float, float],
    options: ScenarioOptions,
    drop_box: bool,
    planner: bool,
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    """One run: mode 5 with the planner (``planner``), or the straight-line control walker;
    the dropped box, if any, falls 5 s after the goal is given."""
    run = Run()
    dropped: list[Box] = []
    drop_sample: list[int] = []
    config = base_config(options)
    with simulated_robot(scene, options.seed, config, camera=planner) as core:
        driver = Driver(core, run.rec)
        run.rec.add(core.state)
        if planner:
            _start(core, driver, goal)
        t_goal = core.now_s

        def maybe_drop(c: RobotCore) -> None:
            if drop_box and not dropped and c.now_s - t_goal >= 5.0:
                drop_sample.append(len(run.rec.truth_xyz) - 1)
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

        if planner:
            reached = _walk_to_goal(core, driver, run, goal, TIMEOUT_S, maybe_drop)
        else:
            reached = _straight_walk(core, driver, run, goal, TIMEOUT_S, maybe_drop)
        driver.for_seconds(0.5)
        nav = core.navigator
        extra: dict[str, object] = {"replans": nav.replans, "route_changes": nav.route_changes}
        if drop_box:
            extra["box_dropped_at_xy_m"] = dropped[0].center_m[:2] if dropped else None
        if planner:
            _plot(options.plot_path, core, run, goal, scene)
    boxes = (*get_scene(scene).boxes, *dropped)
    more: tuple[Criterion, ...] = ()
    if drop_box:
        more = (
            at_least(
                "at least one replan that changes the route", float(nav.route_changes), 1.0, ""
            ),
        )
    return _score(run, boxes, goal, reached, extra, more, drop_sample[0] if drop_sample else 0)


def _standing_control(
    scene: str, goal: tuple[float, float], options: ScenarioOptions, seconds: float
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    """The planner switched off: no goal reaches the robot; it stands for ``seconds``."""
    run = Run()
    with simulated_robot(scene, options.seed, base_config(options)) as core:
        driver = Driver(core, run.rec)
        run.rec.add(core.state)
        driver.for_seconds(seconds)
    return _score(run, get_scene(scene).boxes, goal, False, {})


def _planning_scenario(
    name: str,
    scene: str,
    goal: tuple[float, float],
    options: ScenarioOptions,
    drop_box: bool = False,
) -> ScenarioResult:
    metrics, criteria = _planning_run(scene, goal, options, drop_box, planner=True)
    if drop_box or get_scene(scene).boxes:
        control = ControlRun(
            "straight-line walker (mode 1 steering at the goal on odometry, no map or planner)",
            *_planning_run(scene, goal, options, drop_box, planner=False),
        )
    else:
        seconds = float(metrics["sim_seconds"])  # type: ignore[arg-type]
        control = ControlRun(
            "planner off (no goal given): stands for as long as the run took",
            *_standing_control(scene, goal, options, seconds),
        )
    return ScenarioResult(name, metrics, criteria, (control,))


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


def _unreachable_run(
    options: ScenarioOptions, gate_open: bool
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    goal = (2.2, 0.0)
    run = Run()
    with simulated_robot("planning-pen", options.seed, base_config(options), camera=True) as core:
        driver = Driver(core, run.rec)
        run.rec.add(core.state)
        if gate_open:
            core.submit(SimBoxCommand(action="remove", name="gate"))
        # Look around once (mode 1, in place) so the map holds the whole pen.
        turn_rate = 0.5
        driver.for_seconds(2 * math.pi / turn_rate, yaw_rate=turn_rate)
        driver.for_seconds(1.0)
        core.submit(ModeCommand(mode=5))
        core.submit(GoalCommand(x_m=goal[0], y_m=goal[1]))
        t_goal = core.now_s
        cycle_s = 1.0 / core.navigator.config.replan_rate_hz
        no_path_at = None
        at_no_path = core.state.pose_truth
        # Wait up to two cycles for "no path", then watch the robot for the window after it.
        window_end = math.inf
        for _ in range(round((2 * cycle_s + STILL_WINDOW_S) / core.config.gait.period_s) + 1):
            driver.idle()
            run.sample(core)
            reported = core.navigator.state in (NavState.NO_PATH, NavState.RECOVERING)
            if reported and no_path_at is None:
                no_path_at = core.now_s
                at_no_path = core.state.pose_truth
                window_end = no_path_at + STILL_WINDOW_S
            if core.now_s >= window_end:
                break
        after = core.state.pose_truth
        assert at_no_path is not None and after is not None
        still_m = math.hypot(after.x_m - at_no_path.x_m, after.y_m - at_no_path.y_m)
        watched_s = core.now_s - (no_path_at if no_path_at is not None else t_goal)
        # Open the gate, as the console's "remove box" tool does. The control (gate open from
        # the start) ends here: it has already failed the "no path" criteria, and walking on
        # would cost a minute of camera frames.
        reached = False
        if not gate_open:
            core.submit(SimBoxCommand(action="remove", name="gate"))
            reached = _walk_to_goal(core, driver, run, goal, TIMEOUT_S)
        driver.for_seconds(0.5)
        _plot(options.plot_path, core, run, goal, "planning-unreachable")
        nav = core.navigator
        extra: dict[str, object] = {"replans": nav.replans, "route_changes": nav.route_changes}
    latency = (no_path_at - t_goal) if no_path_at is not None else math.inf
    extra["no_path_after_s"] = round(latency, 3)
    extra["planning_cycle_s"] = cycle_s
    extra["displacement_after_no_path_m"] = round(still_m, 4)
    extra["watched_after_no_path_s"] = round(watched_s, 3)
    boxes = tuple(b for b in get_scene("planning-pen").boxes if b.name != "gate")
    more = (
        at_most("'no path' within one planning cycle", latency, cycle_s + 0.025 + 1e-9, "s"),
        at_most(
            f"stood still after 'no path': true displacement over {STILL_WINDOW_S:g} s "
            f"≤ {100 * STILL_LIMIT_M:g} cm",
            still_m if no_path_at is not None else math.inf,
            STILL_LIMIT_M,
            "m",
        ),
    )
    return _score(run, boxes, goal, reached, extra, more)


@scenario(
    "planning-unreachable", "goal walled off: 'no path' within one cycle, stop; gate removed: go"
)
def planning_unreachable(options: ScenarioOptions) -> ScenarioResult:
    metrics, criteria = _unreachable_run(options, gate_open=False)
    control = ControlRun(
        "gate open from the start: 'no path' must not be reported, the robot must go "
        "(the run ends after the watch window)",
        *_unreachable_run(options, gate_open=True),
    )
    return ScenarioResult("planning-unreachable", metrics, criteria, (control,))
