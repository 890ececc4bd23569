"""``planning-random`` (issue 13): goal after goal on truly free floor, scored on the truth.

Per seed a scene: even seeds a random box field (6–9 boxes, sides 0.15–0.5 m, half of them
rotated, none within 0.8 m of the start), odd seeds the ``room`` scene. Then ``goals`` goals
in a row (25; ``options.extra["goals"]`` overrides, the CI variant uses 3), each drawn on truly
free floor — at least ``GOAL_CLEARANCE_M`` from every box, 1–3.5 m from where the previous goal
left the robot (in truth), and reachable on the true map — sent as the console sends them
(mode 5, a goal command). Scored on the simulator's truth:

* reach rate: goals ended with the truth within ``REACH_M`` (0.15 m) of the goal, ≥ 98 %;
* contacts: PyBullet contact points between any robot link (feet included) and any box,
  sampled after every control tick (a touch shorter than a tick can be missed): 0;
* length: walked ÷ the true lower bound for the body's clearance
  (:func:`scenarios.reference_path.lower_bound_length_m` with
  :func:`scenarios.planning.body_clearance_m`, the planning scenarios' yardstick) over all
  goals ≤ 1.25; the worst goal's ratio is reported too;
* the truth error at every goal (median and worst reported).

The scoring (:func:`score_goals`) is pure and has its own tests, with a control run that must
fail.
"""

from __future__ import annotations

import functools
import math
import statistics
from dataclasses import dataclass

import numpy as np
import pybullet as p

from hexapod.scenarios.drift import matching_off_and_on
from hexapod.scenarios.ground_truth_map import shortest_length_m, true_planning_map
from hexapod.scenarios.harness import Driver, Recorder, simulated_robot
from hexapod.scenarios.planning import body_clearance_m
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
from hexapod.sim.scenes import Box, Scene, block, get_scene
from robot_core.config import RobotConfig
from robot_core.mapping import PLANNING_GRID
from robot_core.messages import GoalCommand, ModeCommand
from robot_core.navigation import NavState
from robot_core.planning.cells import is_blocked
from robot_core.runtime.core import RobotCore

REACH_M = 0.15
REACH_RATE_MIN = 0.98
LENGTH_RATIO_MAX = 1.25
GOAL_CLEARANCE_M = 0.45
GOAL_RANGE_M = (1.0, 3.5)
GOAL_TIMEOUT_S = 60.0
DEFAULT_GOALS = 25
CI_GOALS = 3


def random_field(rng: np.random.Generator) -> tuple[Box, ...]:
    """6–9 boxes of sides 0.15–0.5 m (half rotated) in a 6 m × 6 m field around the start."""
    boxes: list[Box] = []
    n = int(rng.integers(6, 10))
    while len(boxes) < n:
        x, y = (float(v) for v in rng.uniform(-3.0, 3.0, 2))
        if math.hypot(x, y) < 0.8:
            continue
        sx, sy = (float(v) for v in rng.uniform(0.15, 0.5, 2))
        h = float(rng.uniform(0.2, 0.35))
        yaw = float(rng.uniform(-math.pi / 2, math.pi / 2)) if rng.random() < 0.5 else 0.0
        boxes.append(block(f"rand_{len(boxes)}", x, y, (sx, sy, h), yaw))
    return tuple(boxes)


def scene_for_seed(seed: int) -> Scene:
    if seed % 2:
        return get_scene("room")
    rng = np.random.default_rng(seed)
    return Scene(f"planning-random-{seed}", boxes=random_field(rng), description="random boxes")


def box_distance_m(boxes: tuple[Box, ...], x: float, y: float) -> float:
    return min((b.distance_xy_m(x, y) for b in boxes), default=math.inf)


def draw_goal(
    rng: np.random.Generator,
    boxes: tuple[Box, ...],
    from_xy: tuple[float, float],
    bounds_m: float,
    attempts: int = 2000,
) -> tuple[float, float]:
    """A goal on truly free floor, ``GOAL_RANGE_M`` from ``from_xy``, reachable in truth."""
    lethal = is_blocked(true_planning_map(boxes))
    for _ in range(attempts):
        r = float(rng.uniform(*GOAL_RANGE_M))
        a = float(rng.uniform(-math.pi, math.pi))
        x, y = from_xy[0] + r * math.cos(a), from_xy[1] + r * math.sin(a)
        if max(abs(x), abs(y)) > bounds_m or box_distance_m(boxes, x, y) < GOAL_CLEARANCE_M:
            continue
        (cell,), _ = PLANNING_GRID.world_to_cell([[x, y]])
        if lethal[int(cell[0]), int(cell[1])]:
            continue
        if math.isfinite(shortest_length_m(boxes, from_xy, (x, y))):
            return (round(x, 3), round(y, 3))
    raise RuntimeError(f"no free goal found from {from_xy} in {attempts} attempts")


@dataclass(frozen=True)
class GoalRun:
    """One goal's outcome, in truth."""

    goal_xy_m: tuple[float, float]
    start_xy_m: tuple[float, float]
    end_xy_m: tuple[float, float]
    walked_m: float
    shortest_m: float
    status: str
    pose_error_m: float | None = None
    """How far the robot's own pose (the map pose it navigates by) was from the truth at the
    goal's end; None where not measured."""
    heading_error_deg: float | None = None
    """The robot's heading minus the true heading at the goal's end (degrees, wrapped); the
    position error of the goals after it grows with it (docs/localisation.md)."""

    @property
    def error_m(self) -> float:
        return math.dist(self.end_xy_m, self.goal_xy_m)

    @property
    def ratio(self) -> float:
        return self.walked_m / self.shortest_m if self.shortest_m > 0 else math.inf


def score_goals(name: str, runs: list[GoalRun], contacts: set[str]) -> ScenarioResult:
    """Reach rate, contacts, length ratio and truth errors of a row of goals."""
    errors = [r.error_m for r in runs]
    reached = sum(1 for e in errors if e <= REACH_M)
    rate = reached / len(runs) if runs else 0.0
    walked = sum(r.walked_m for r in runs)
    shortest = sum(r.shortest_m for r in runs)
    total_ratio = walked / shortest if shortest > 0 else math.inf
    metrics = {
        "goals": len(runs),
        "reached_within_0.15_m": reached,
        "reach_rate": round(rate, 4),
        "box_contacts": sorted(contacts),
        "length_ratio_total": round(total_ratio, 3),
        "length_ratio_worst": round(max((r.ratio for r in runs), default=math.inf), 3),
        "truth_error_median_m": round(statistics.median(errors), 3) if errors else None,
        "truth_error_worst_m": round(max(errors), 3) if errors else None,
        "per_goal": [
            {
                "goal_xy_m": r.goal_xy_m,
                "truth_error_m": round(r.error_m, 3),
                "walked_m": round(r.walked_m, 3),
                "shortest_m": round(r.shortest_m, 3),
                "status": r.status,
                "pose_error_m": None if r.pose_error_m is None else round(r.pose_error_m, 3),
                "heading_error_deg": (
                    None if r.heading_error_deg is None else round(r.heading_error_deg, 2)
                ),
            }
            for r in runs
        ],
    }
    criteria = (
        at_least("≥ 98 % of goals reached within 0.15 m (truth)", rate, REACH_RATE_MIN, ""),
        Criterion("zero contacts with boxes", not contacts, f"contacts: {sorted(contacts)}"),
        at_most("walked ≤ 1.25 × true shortest", total_ratio, LENGTH_RATIO_MAX, "×"),
    )
    return ScenarioResult(name, metrics, criteria)


def _box_contacts(core: RobotCore) -> set[str]:
    hw = core.hardware
    world = getattr(hw, "world", None)
    if world is None:
        return set()
    cid, robot = hw.client_id, hw.robot_id  # type: ignore[attr-defined]
    found: set[str] = set()
    for name in world.box_names():
        if p.getContactPoints(bodyA=robot, bodyB=world.body_id(name), physicsClientId=cid):
            found.add(name)
    return found


def _truth_xy(core: RobotCore) -> tuple[float, float]:
    t = core.state.pose_truth
    assert t is not None
    return (t.x_m, t.y_m)


def run_goals(
    scene: Scene,
    seed: int,
    n_goals: int,
    ideal_sensors: bool,
    name: str = "planning-random",
    config: RobotConfig | None = None,
) -> ScenarioResult:
    rng = np.random.default_rng(10_000 + seed)
    boxes = scene.boxes
    bounds = 1.6 if scene.name == "room" else 3.5
    runs: list[GoalRun] = []
    contacts: set[str] = set()
    rec = Recorder()
    with simulated_robot(
        scene, seed, config=config, camera=True, ideal_sensors=ideal_sensors
    ) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=5))
        for _ in range(8):
            driver.idle()
        ticks = round(GOAL_TIMEOUT_S / core.config.gait.period_s)
        for _ in range(n_goals):
            start = _truth_xy(core)
            goal = draw_goal(rng, boxes, start, bounds)
            core.submit(GoalCommand(x_m=goal[0], y_m=goal[1]))
            walked, last = 0.0, start
            for _ in range(ticks):
                driver.idle()
                now = _truth_xy(core)
                walked += math.dist(now, last)
                last = now
                contacts |= _box_contacts(core)
                if core.navigator.state in (NavState.GOAL_REACHED, NavState.NO_PATH):
                    break
            status = core.navigator.state.value
            if core.navigator.detail:
                status += f": {core.navigator.detail}"
            bound = lower_bound_length_m(boxes, body_clearance_m(), start, goal)
            estimate = core.state.pose_odom  # the map pose everything navigates by
            pose_error = math.dist((estimate.x_m, estimate.y_m), last)
            truth = core.state.pose_truth
            assert truth is not None
            heading_error = math.degrees(
                math.remainder(estimate.yaw_rad - truth.yaw_rad, 2 * math.pi)
            )
            runs.append(
                GoalRun(goal, start, last, walked, bound, status, pose_error, heading_error)
            )
    result = score_goals(name, runs, contacts)
    # Control: the same goals scored for a robot that stays where each goal found it (it must
    # fail the reach criterion; it shows the score reads the truth, not the robot's word).
    still = [GoalRun(r.goal_xy_m, r.start_xy_m, r.start_xy_m, 0.0, r.shortest_m, "") for r in runs]
    control = score_goals(name, still, set())
    result.metrics["scene"] = scene.name
    result.metrics["seed"] = seed
    result.metrics["localisation_matching"] = core.config.localisation.matching
    return ScenarioResult(
        result.name,
        result.metrics,
        result.criteria,
        (ControlRun("robot that does not walk", control.metrics, control.criteria),),
    )


@scenario(
    "planning-random",
    "25 goals in a row on free floor (random boxes on even seeds, the room on odd), truth-scored",
)
def planning_random(options: ScenarioOptions) -> ScenarioResult:
    n = int(options.extra.get("goals", DEFAULT_GOALS))
    return run_goals(scene_for_seed(options.seed), options.seed, n, options.ideal_sensors)


@scenario(
    "planning-random-short",
    "planning-random's CI variant: 3 goals in a row per seed, same scenes and scoring",
)
def planning_random_short(options: ScenarioOptions) -> ScenarioResult:
    n = int(options.extra.get("goals", CI_GOALS))
    return run_goals(
        scene_for_seed(options.seed),
        options.seed,
        n,
        options.ideal_sensors,
        "planning-random-short",
    )


def _drift_run(seed: int, config: RobotConfig, n_goals: int) -> dict[str, object]:
    result = run_goals(scene_for_seed(seed), seed, n_goals, ideal_sensors=False, config=config)
    return {**result.metrics, "passed": result.passed}


def drift_table(seeds: tuple[int, ...], n_goals: int = DEFAULT_GOALS, workers: int = 2) -> str:
    """Issue 14's measured drift after goals in a row: the robot's pose error (its own pose
    against the truth) after the 8th and the last goal, and how many goals ended within
    ``REACH_M`` in truth, scan matching off and on, on the same seeds (``python -m
    hexapod.scenarios.planning_random 0-1 [goals]``); a Markdown table."""
    runs = matching_off_and_on(functools.partial(_drift_run, n_goals=n_goals), seeds, workers)
    lines = [
        "| seed | scene | matching | reached (truth ≤ 0.15 m) | truth error median / worst "
        "| pose error after goal 8 | pose error at the end | heading error after goal 8 / "
        "at the end | contacts |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (seed, matching), m in runs.items():
        per_goal: list[dict[str, object]] = m["per_goal"]  # type: ignore[assignment]
        after_8 = f"{per_goal[7]['pose_error_m']} m" if len(per_goal) >= 8 else "–"
        heading_8 = f"{per_goal[7]['heading_error_deg']}°" if len(per_goal) >= 8 else "–"
        lines.append(
            f"| {seed} | {m['scene']} | {'on' if matching else 'off'} "
            f"| {m['reached_within_0.15_m']} / {m['goals']} "
            f"| {m['truth_error_median_m']} / {m['truth_error_worst_m']} m "
            f"| {after_8} | {per_goal[-1]['pose_error_m']} m "
            f"| {heading_8} / {per_goal[-1]['heading_error_deg']}° "
            f"| {len(m['box_contacts'])} |"  # type: ignore[arg-type]
        )
    return "\n".join(lines)


if __name__ == "__main__":
    import sys

    from hexapod.scenarios.seeds import parse_seeds

    seeds = parse_seeds(sys.argv[1] if len(sys.argv) > 1 else "0-1")
    print(drift_table(seeds, int(sys.argv[2]) if len(sys.argv) > 2 else DEFAULT_GOALS))
