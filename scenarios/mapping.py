"""Mapping in a room (thesis 3.10, 4.2): the camera's map against the true obstacles.

The robot (mode 1, odometry poses) looks at the room, walks, turns a full circle, faces a box,
sees it removed, and turns away. Scored on the simulator's ground truth:

- agreement: tolerant IoU of occupied map cells with the true obstacle footprints. The camera
  sees an obstacle's faces, never its inside, so the reference is the *visible* footprint —
  true obstacle cells next to a cell the map holds as free — and a map cell within one cell
  (0.05 m) of a true one counts as right (the issue's "one-cell tolerance");
- false obstacles: occupied cells farther than one cell from any true obstacle, as a share of
  the free area the map has seen;
- removal: after a box is taken away, how long until none of its cells is occupied any more
  (the camera is looking at it when it goes);
- memory: boxes that left the field of view keep their cells.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt

from robot_core.mapping import OCCUPANCY_GRID
from robot_core.mapping.grid import CellState
from robot_core.mapping.planning_map import inflate
from robot_core.messages import SimBoxCommand
from robot_core.runtime.core import RobotCore
from scenarios.ground_truth_map import rasterise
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

SCENE = "room"
REMOVED = "box_a"
TURN_RATE = 0.5
BAND_M = (0.04, 0.40)
HALF_FOV_RAD = math.radians(29.0)


def _turn_by(driver: Driver, angle_rad: float) -> None:
    """Turn in place by ``angle_rad`` on odometry, then settle."""
    driver.turn_by(angle_rad, TURN_RATE, 2.5, 0.01, 40.0)
    driver.for_seconds(0.6)


def _cells_of(box: Box) -> npt.NDArray[np.bool_]:
    return rasterise([box], OCCUPANCY_GRID, BAND_M, grow_half_cell=False)


def _in_view(core: RobotCore, box: Box) -> bool:
    p = core.state.pose_truth
    assert p is not None
    bearing = math.atan2(box.center_m[1] - p.y_m, box.center_m[0] - p.x_m) - p.yaw_rad
    return abs(math.remainder(bearing, 2 * math.pi)) < HALF_FOV_RAD + math.radians(10)


def _agreement(
    occupied: npt.NDArray[np.bool_], free: npt.NDArray[np.bool_], truth: npt.NDArray[np.bool_]
) -> dict[str, float]:
    visible = truth & inflate(free, 1)
    near_map = inflate(occupied, 1)
    near_truth = inflate(truth, 1)
    tp = int(np.count_nonzero(visible & near_map))
    fn = int(np.count_nonzero(visible & ~near_map))
    fp = int(np.count_nonzero(occupied & ~near_truth))
    seen_free = int(np.count_nonzero(free))
    return {
        "iou_tolerant": tp / max(1, tp + fn + fp),
        "visible_true_cells": float(tp + fn),
        "false_obstacle_cells": float(fp),
        "seen_free_cells": float(seen_free),
        "false_obstacle_share": fp / max(1, seen_free),
    }


@scenario("mapping", "room mapping: IoU with true obstacles, false cells, removal, memory")
def mapping(options: ScenarioOptions) -> ScenarioResult:
    scene = get_scene(SCENE)
    boxes = {b.name: b for b in scene.boxes}
    rec = Recorder()
    with simulated_robot(
        SCENE, options.seed, camera=True, ideal_sensors=options.ideal_sensors
    ) as core:
        assert core.world is not None
        driver = Driver(core, rec)
        rec.add(core.state)
        driver.for_seconds(1.0)
        driver.for_seconds(5.0, forward=0.08)
        driver.for_seconds(0.5)
        _turn_by(driver, 2 * math.pi - 0.01)
        seen_after_turn = core.world.occupancy_states() == CellState.OCCUPIED
        # Face the box that will be removed, let the map settle, take it away.
        removed = boxes[REMOVED]
        p = core.state.pose_odom
        bearing = math.atan2(removed.center_m[1] - p.y_m, removed.center_m[0] - p.x_m)
        _turn_by(driver, math.remainder(bearing - p.yaw_rad, 2 * math.pi))
        driver.for_seconds(1.0)
        box_cells = _cells_of(removed)
        near_box = inflate(box_cells, 1)
        occupied_before = int(np.count_nonzero(seen_after_turn & near_box))
        core.submit(SimBoxCommand(action="remove", name=REMOVED))
        t_removed = core.now_s
        cleared_after = math.inf
        for _ in range(round(6.0 / core.config.gait.period_s)):
            driver.for_seconds(core.config.gait.period_s)
            still = core.world.occupancy_states()[near_box] == CellState.OCCUPIED
            if not still.any():
                cleared_after = core.now_s - t_removed
                break
        # Turn away: the boxes out of view must stay in the map.
        _turn_by(driver, -math.pi / 2)
        states = core.world.occupancy_states()
        occupied = states == CellState.OCCUPIED
        free = states == CellState.FREE
        kept: dict[str, float] = {}
        for name, box in boxes.items():
            if name == REMOVED or _in_view(core, box) or name.startswith("wall"):
                continue
            before = seen_after_turn & inflate(_cells_of(box), 1)
            if before.any():
                kept[name] = float(np.count_nonzero(occupied & before) / np.count_nonzero(before))
        truth = rasterise(
            [b for b in scene.boxes if b.name != REMOVED], OCCUPANCY_GRID, BAND_M, False
        )
        scores = _agreement(occupied, free, truth)
        if options.plot_path is not None:
            _plot(options.plot_path, core, states)
        frames, bad = core.world.frames, core.world.bad_frames
    kept_min = min(kept.values()) if kept else 0.0
    metrics = {
        **{k: round(v, 4) for k, v in scores.items()},
        "removed_box": REMOVED,
        "removed_box_cells_seen": occupied_before,
        "removed_box_cleared_after_s": round(cleared_after, 3),
        "boxes_out_of_view_kept_share": {k: round(v, 3) for k, v in kept.items()},
        "depth_frames": frames,
        "bad_frames": bad,
        "pose_source": "odometry",
        "note": "IoU over the visible footprint with a one-cell (0.05 m) tolerance",
    }
    criteria = (
        at_least(
            "map agrees with true obstacles: tolerant IoU ≥ 0.8", scores["iou_tolerant"], 0.8, ""
        ),
        at_most(
            "false obstacle cells ≤ 1 % of seen free area",
            100 * scores["false_obstacle_share"],
            1.0,
            "%",
        ),
        Criterion(
            "the removed box had been mapped", occupied_before > 0, f"{occupied_before} cells"
        ),
        at_most("removed box clears within 2 s", cleared_after, 2.0, "s"),
        Criterion(
            "boxes out of view stay in the map",
            bool(kept) and kept_min >= 0.9,
            f"share of their cells kept: {kept or 'no box out of view'}",
        ),
    )
    return ScenarioResult("mapping", metrics, criteria)


def _plot(path: Path, core: RobotCore, states: npt.NDArray[np.uint8]) -> None:
    """Like the thesis's Fig. 4.6: the point cloud, the occupancy map, the planning map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from scenarios.plotting import STATE_COLOURS

    world = core.world
    assert world is not None and world.last_depth is not None and core.frame is not None
    pose = world.pose_for(core.frame, core.pose, core.attitude)
    points, _ = world.mapper.points_level(world.last_depth, pose)
    fig, axes = plt.subplots(1, 3, figsize=(15, 5), dpi=100)
    ax = axes[0]
    sc = ax.scatter(
        points[::3, 0], points[::3, 1], c=points[::3, 2], s=1, cmap="viridis", vmin=0, vmax=0.5
    )
    fig.colorbar(sc, ax=ax, label="height above floor (m)")
    ax.set_title("point cloud (last frame, level frame, top view)")
    ax.set_aspect("equal")
    lo = OCCUPANCY_GRID.min_m
    for ax, image, title, cmap in (
        (axes[1], states, "occupancy map 400×400 @ 0.05 m", STATE_COLOURS),
        (axes[2], world.planning_map(), "planning map 200×200 @ 0.1 m (4-cell margin)", "magma_r"),
    ):
        ax.imshow(
            image.T, origin="lower", extent=(lo, -lo, lo, -lo), cmap=cmap, interpolation="nearest"
        )
        ax.set_xlim(-2.5, 2.5)
        ax.set_ylim(-2.5, 2.5)
        ax.set_title(title)
    for ax in axes:
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
