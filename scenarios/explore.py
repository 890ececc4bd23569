"""``explore`` (issue 14, item 4): "map the room" in mode 5, scored on the simulator's truth.

Per seed a walled floor: odd seeds the ``room`` scene (4 m × 4 m, four boxes: a turn in place
at the start sees nearly all of it), even seeds planning-random's random box field (6–9
boxes, sides 0.15–0.5 m, half of them rotated, none within 0.8 m of the start) inside walls
enclosing 7 m × 7 m (beyond the camera's 3.3 m floor range from the start: frontier after
frontier). The robot stands in mode 5, then gets the explore command
the page's "Map the room" button sends, and is left alone for up to ``LIMIT_S`` of robot time.

The truly reachable floor is the floor (inside the walls, outside every box) that the robot's
body can cover: the cells its centre can reach from the start on the true planning map (the
inscribed radius around every obstacle lethal), grown by that radius. Scored on it:

* known share: the reachable floor's occupancy cells the robot's map knows (free or
  occupied), ≥ 90 % within ``LIMIT_S`` (5 minutes of robot time);
* contacts: PyBullet contact points between any robot link and any box or wall: 0;
* reported: the time to 90 %, whether the exploration ended by itself and when, the known
  share against time, the frontier goals, and the map's tolerant IoU with the true obstacle
  faces (one cell, 5 cm, either way).

Control: a robot that stands in mode 5 and never explores, scored the same way (the map it
has after the same standing time at the start): it must fail the known share.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt

from hexapod.scenarios.drift import matching_off_and_on
from hexapod.scenarios.ground_truth_map import rasterise, true_planning_map
from hexapod.scenarios.harness import Driver, Recorder, simulated_robot
from hexapod.scenarios.planning_random import _box_contacts, random_field
from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    scenario,
)
from hexapod.sim.scenes import Box, Scene, get_scene, walls
from robot_core.config import RobotConfig
from robot_core.mapping import OCCUPANCY_GRID, PLANNING_GRID, MappingConfig
from robot_core.mapping.grid import CellState
from robot_core.mapping.planning_map import inflate
from robot_core.messages import GoalCommand, ModeCommand
from robot_core.navigation.explore import known_share
from robot_core.planning.cells import is_blocked

FIELD_M = 7.0
LIMIT_S = 300.0
SHORT_LIMIT_S = 90.0
"""explore-short's: on seeds 0-9 the field reached 90 % in 40-75 s (docs/scenarios.md)."""
KNOWN_MIN = 0.90
SAMPLE_S = 5.0
STAND_S = 5.0
"""Standing in mode 5 before the explore command (the control's whole run)."""


def walled_field(rng: np.random.Generator) -> tuple[Box, ...]:
    """planning-random's random box field (6–9 boxes, sides 0.15–0.5 m, half rotated, none
    within 0.8 m of the start, in ±3 m) inside walls enclosing ``FIELD_M`` × ``FIELD_M``."""
    return (*walls("wall", FIELD_M, FIELD_M), *random_field(rng))


def scene_for_seed(seed: int) -> Scene:
    if seed % 2:
        return get_scene("room")
    rng = np.random.default_rng(20_000 + seed)
    return Scene(f"explore-{seed}", boxes=walled_field(rng), description="walled box field")


def reachable_floor(
    boxes: tuple[Box, ...], start_xy_m: tuple[float, float]
) -> npt.NDArray[np.bool_]:
    """Occupancy cells of floor the robot's body can cover from the start (see the module)."""
    lethal = is_blocked(true_planning_map(boxes)).astype(np.uint8)
    _, labels = cv2.connectedComponents(1 - lethal, connectivity=8)
    (c,), _ = PLANNING_GRID.world_to_cell([start_xy_m])
    centre = labels == labels[int(c[0]), int(c[1])]
    radius_cells = math.ceil(MappingConfig().inscribed_radius_m / PLANNING_GRID.resolution_m)
    body = inflate(centre, radius_cells)
    factor = round(PLANNING_GRID.resolution_m / OCCUPANCY_GRID.resolution_m)
    body_fine = np.repeat(np.repeat(body, factor, 0), factor, 1)
    solid = rasterise(boxes, OCCUPANCY_GRID, (0.0, 2.0), grow_half_cell=False)
    return np.asarray(body_fine & ~solid)


def obstacle_faces(boxes: tuple[Box, ...]) -> npt.NDArray[np.bool_]:
    """Occupancy cells on the boundary of the obstacles' footprints (what a camera can see)."""
    solid = rasterise(boxes, OCCUPANCY_GRID, (0.04, 0.40), grow_half_cell=False).astype(np.uint8)
    inner = cv2.erode(solid, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT)
    return np.asarray((solid > 0) & ~(inner > 0))


def faces_iou(states: npt.NDArray[np.uint8], faces: npt.NDArray[np.bool_]) -> float:
    """Tolerant IoU of the map's occupied cells with the true obstacle faces (one cell)."""
    occupied = states == CellState.OCCUPIED
    tp = int(np.count_nonzero(faces & inflate(occupied, 1)))
    fn = int(np.count_nonzero(faces & ~inflate(occupied, 1)))
    fp = int(np.count_nonzero(occupied & ~inflate(faces, 1)))
    return tp / max(1, tp + fn + fp)


def _score(
    name: str,
    share: float,
    contacts: set[str],
    metrics: dict[str, object],
    limit_s: float,
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    criteria = (
        at_least(
            f"≥ {KNOWN_MIN:.0%} of the reachable floor known within {limit_s:g} s",
            100 * share,
            100 * KNOWN_MIN,
            "%",
        ),
        Criterion(
            "zero contacts with boxes or walls", not contacts, f"contacts: {sorted(contacts)}"
        ),
    )
    return {"run": name, **metrics}, criteria


def run_explore(
    seed: int,
    ideal_sensors: bool,
    limit_s: float = LIMIT_S,
    config: RobotConfig | None = None,
    name: str = "explore",
) -> ScenarioResult:
    scene = scene_for_seed(seed)
    floor = reachable_floor(scene.boxes, (0.0, 0.0))
    faces = obstacle_faces(scene.boxes)
    contacts: set[str] = set()
    curve: list[tuple[float, float]] = []
    rec = Recorder()
    with simulated_robot(
        scene, seed, config=config, camera=True, ideal_sensors=ideal_sensors
    ) as core:
        assert core.world is not None
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=5))
        period = core.config.gait.period_s
        for _ in range(round(STAND_S / period)):
            driver.idle()
            contacts |= _box_contacts(core)
        standing = core.world.occupancy_states()
        core.submit(GoalCommand(explore=True))
        t0 = core.now_s
        next_sample = 0.0
        ended_s: float | None = None
        reached_s: float | None = None
        for _ in range(round(limit_s / period)):
            driver.idle()
            contacts |= _box_contacts(core)
            t = core.now_s - t0
            if t >= next_sample:
                share = known_share(core.world.occupancy_states(), floor)
                curve.append((round(t, 1), round(100 * share, 1)))
                if reached_s is None and share >= KNOWN_MIN:
                    reached_s = t
                next_sample += SAMPLE_S
            if not core.explore.active:
                ended_s = t
                break
        states = core.world.occupancy_states()
        t_end = core.now_s - t0
        if not curve or curve[-1][0] < round(t_end, 1):
            curve.append((round(t_end, 1), round(100 * known_share(states, floor), 1)))
        if reached_s is None and known_share(states, floor) >= KNOWN_MIN:
            reached_s = t_end
        exploration = core.explore.exploration
        assert exploration is not None
        pose = core.state.pose_truth
        assert pose is not None
        estimate = core.state.pose_odom  # the map pose everything navigates by
    share = known_share(states, floor)
    metrics: dict[str, object] = {
        "scene": scene.name,
        "seed": seed,
        "known_share_pct": round(100 * share, 1),
        "reachable_floor_m2": round(float(floor.sum()) * OCCUPANCY_GRID.resolution_m**2, 2),
        "time_to_90_pct_s": None if reached_s is None else round(reached_s, 1),
        "ended_by_itself_s": None if ended_s is None else round(ended_s, 1),
        "explore_detail": exploration.detail,
        "frontier_goals": exploration.goals,
        "frontiers_given_up": len(exploration.given_up),
        "known_free_m2_robot": round(exploration.known_free_m2, 2),
        "faces_iou_tolerant": round(faces_iou(states, faces), 3),
        "known_share_vs_time_pct": curve,
        "box_contacts": sorted(contacts),
        "truth_end_xy_m": (round(pose.x_m, 3), round(pose.y_m, 3)),
        "pose_error_end_m": round(math.hypot(estimate.x_m - pose.x_m, estimate.y_m - pose.y_m), 3),
        "localisation_matching": core.config.localisation.matching,
    }
    metrics, criteria = _score(name, share, contacts, metrics, limit_s)
    still_share = known_share(standing, floor)
    control_metrics, control_criteria = _score(
        "standing in mode 5, never exploring",
        still_share,
        set(),
        {"known_share_pct": round(100 * still_share, 1), "stood_s": STAND_S},
        limit_s,
    )
    return ScenarioResult(
        name,
        metrics,
        criteria,
        (ControlRun("robot that never explores", control_metrics, control_criteria),),
    )


@scenario(
    "explore",
    "map the room: frontier after frontier in mode 5 (the room, or walls around random boxes)",
)
def explore(options: ScenarioOptions) -> ScenarioResult:
    limit = float(options.extra.get("limit_s", LIMIT_S))
    return run_explore(options.seed, options.ideal_sensors, limit)


@scenario(
    "explore-short",
    f"explore's CI variant: the same scenes and scoring, {SHORT_LIMIT_S:g} s of robot time",
)
def explore_short(options: ScenarioOptions) -> ScenarioResult:
    return run_explore(options.seed, options.ideal_sensors, SHORT_LIMIT_S, name="explore-short")


__all__ = ["faces_iou", "obstacle_faces", "reachable_floor", "run_explore", "scene_for_seed"]


def _drift_run(seed: int, config: RobotConfig) -> dict[str, object]:
    result = run_explore(seed, ideal_sensors=False, config=config)
    return {**result.metrics, "passed": result.passed}


def drift_table(seeds: tuple[int, ...], workers: int = 2) -> str:
    """Issue 14's measured drift after an exploration: the truth error of the map pose at the
    end, scan matching on and off, on the same seeds (``python -m hexapod.scenarios.explore
    0-4``); a Markdown table."""
    runs = matching_off_and_on(_drift_run, seeds, workers)
    lines = [
        "| seed | scene | matching | known | 90 % after | ended after | goals | contacts "
        "| faces IoU | pose error at the end |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (seed, matching), m in runs.items():
        lines.append(
            f"| {seed} | {m['scene']} | {'on' if matching else 'off'} | {m['known_share_pct']} % "
            f"| {m['time_to_90_pct_s']} s | {m['ended_by_itself_s']} s | {m['frontier_goals']} "
            f"| {len(m['box_contacts'])} | {m['faces_iou_tolerant']} | {m['pose_error_end_m']} m |"  # type: ignore[arg-type]
        )
    return "\n".join(lines)


if __name__ == "__main__":
    import sys

    from hexapod.scenarios.seeds import parse_seeds

    print(drift_table(parse_seeds(sys.argv[1] if len(sys.argv) > 1 else "0-4")))
