"""Mapping in a room (thesis 3.10, 4.2): the camera's map against the true obstacles.

The robot (mode 1, odometry poses) looks at the room, walks, turns a full circle, faces a box,
sees it removed, and turns away. Scored on the simulator's ground truth:

- agreement: tolerant IoU of occupied map cells with the true obstacle footprints. The camera
  sees an obstacle's faces, never its inside, so the reference is what the camera *could have
  seen*: the true scene ray-cast from the true camera pose of every depth frame of the run
  (:mod:`scenarios.visibility`; independent of the robot's map), the true obstacle cells
  within one cell of such a return. A map cell within one cell (0.05 m) of a true one counts
  as right (the "one-cell tolerance");
- false obstacles: occupied cells farther than one cell from any true obstacle, as a share of
  the free area the map has seen;
- removal: after a box is taken away, how long until none of its cells is occupied any more
  (the camera is looking at it when it goes);
- memory: boxes that left the field of view keep their cells.

Control: the same run with the camera mounted 10° off in yaw from where robot-core believes it
is (a wrong camera pose): its map is rotated, so the agreement must fail.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import numpy.typing as npt

from hexapod.scenarios.ground_truth_map import rasterise
from hexapod.scenarios.harness import Driver, Recorder, base_config, simulated_robot
from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    at_most,
    scenario,
)
from hexapod.scenarios.visibility import CameraShot, seen_obstacle_cells
from hexapod.sim.scenes import Box, get_scene
from robot_core.mapping import OCCUPANCY_GRID
from robot_core.mapping.grid import CellState
from robot_core.mapping.planning_map import inflate
from robot_core.messages import SimBoxCommand
from robot_core.perception.frames import RigidTransform
from robot_core.runtime.core import RobotCore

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
    occupied: npt.NDArray[np.bool_],
    free: npt.NDArray[np.bool_],
    truth: npt.NDArray[np.bool_],
    seen: npt.NDArray[np.bool_],
) -> dict[str, float]:
    """IoU over the true obstacle cells the camera could have seen (``seen``: cells of true
    returns), one-cell tolerance both ways; false obstacles against the map's seen free area."""
    visible = truth & inflate(seen, 1)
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


IOU_LIMIT = 0.8
FALSE_SHARE_LIMIT_PCT = 1.0
CLEAR_LIMIT_S = 2.0
KEPT_LIMIT = 0.9
WRONG_CAMERA_YAW_DEG = 10.0
REFERENCE_DECIMATION = 8
"""Every 8th pixel ray of the reference: 1.5° apart, ≤ 5 cm up to 1.9 m and 9 cm at the 3.5 m
range, gaps the reference's one-cell dilation closes (the full 320×240 costs 64× the rays)."""


def _mapping_run(
    options: ScenarioOptions, camera_yaw_error_deg: float = 0.0
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    scene = get_scene(SCENE)
    boxes = {b.name: b for b in scene.boxes}
    config = base_config(options)
    believed = config.perception.camera
    r, pt, y = believed.mount_rpy_rad
    real_camera = dataclasses.replace(
        believed, mount_rpy_rad=(r, pt, y + math.radians(camera_yaw_error_deg))
    )
    rec = Recorder()
    shots: list[CameraShot] = []

    def shoot(core: RobotCore) -> None:
        frame = core.frame
        if frame is None or frame.depth is None or frame.ground_truth is None:
            return
        t = core.state.pose_truth
        assert t is not None
        T_world_body = RigidTransform.from_xyz_rpy(
            (t.x_m, t.y_m, t.z_m), (t.roll_rad, t.pitch_rad, t.yaw_rad)
        )
        shots.append(CameraShot(frame.stamp_s, T_world_body @ real_camera.T_body_camera()))

    with simulated_robot(
        SCENE, options.seed, config, camera=True, camera_config=real_camera
    ) as core:
        assert core.world is not None
        driver = Driver(core, rec, on_tick=shoot)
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
        if options.plot_path is not None and camera_yaw_error_deg == 0.0:
            _plot(options.plot_path, core, states)
        frames, bad = core.world.frames, core.world.bad_frames
    standing = tuple(b for b in scene.boxes if b.name != REMOVED)
    seen, rays = seen_obstacle_cells(
        (
            (scene.boxes, [s for s in shots if s.stamp_s < t_removed]),
            (standing, [s for s in shots if s.stamp_s >= t_removed]),
        ),
        real_camera,
        OCCUPANCY_GRID,
        BAND_M,
        REFERENCE_DECIMATION,
    )
    truth = rasterise(standing, OCCUPANCY_GRID, BAND_M, False)
    scores = _agreement(occupied, free, truth, seen)
    kept_min = min(kept.values()) if kept else 0.0
    metrics: dict[str, object] = {
        **{k: round(v, 4) for k, v in scores.items()},
        "removed_box": REMOVED,
        "removed_box_cells_seen": occupied_before,
        "removed_box_cleared_after_s": round(cleared_after, 3),
        "boxes_out_of_view_kept_share": {k: round(v, 3) for k, v in kept.items()},
        "depth_frames": frames,
        "bad_frames": bad,
        "reference_shots": len(shots),
        "reference_rays": rays,
        "pose_source": config.map_pose_source,
        "camera_yaw_error_deg": camera_yaw_error_deg,
        "note": "IoU over the true cells the camera could have seen, one-cell (0.05 m) tolerance",
    }
    criteria = (
        at_least(
            f"map agrees with true obstacles: tolerant IoU ≥ {IOU_LIMIT}",
            scores["iou_tolerant"],
            IOU_LIMIT,
            "",
        ),
        at_most(
            f"false obstacle cells ≤ {FALSE_SHARE_LIMIT_PCT:g} % of seen free area",
            100 * scores["false_obstacle_share"],
            FALSE_SHARE_LIMIT_PCT,
            "%",
        ),
        Criterion(
            "the removed box had been mapped", occupied_before > 0, f"{occupied_before} cells"
        ),
        at_most(
            f"removed box clears within {CLEAR_LIMIT_S:g} s", cleared_after, CLEAR_LIMIT_S, "s"
        ),
        Criterion(
            "boxes out of view stay in the map",
            bool(kept) and kept_min >= KEPT_LIMIT,
            f"share of their cells kept: {kept or 'no box out of view'}",
        ),
    )
    return metrics, criteria


@scenario("mapping", "room mapping: IoU with true obstacles, false cells, removal, memory")
def mapping(options: ScenarioOptions) -> ScenarioResult:
    metrics, criteria = _mapping_run(options)
    control = ControlRun(
        f"camera pose wrong by {WRONG_CAMERA_YAW_DEG:g}° of yaw (robot-core assumes the mount)",
        *_mapping_run(options, WRONG_CAMERA_YAW_DEG),
    )
    return ScenarioResult("mapping", metrics, criteria, (control,))


def _plot(path: Path, core: RobotCore, states: npt.NDArray[np.uint8]) -> None:
    """Like the thesis's Fig. 4.6: the point cloud, the occupancy map, the planning map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hexapod.scenarios.plotting import STATE_COLOURS

    world = core.world
    assert world is not None and world.last_depth is not None and core.frame is not None
    pose = world.pose_for(core.frame.ground_truth, core.pose, core.attitude)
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
