"""Bus messages of robot-core's world model: the map, the navigation status, a depth preview.

Built on demand by the bus node at their own rates (map ≤ 5 Hz on change, nav on change and
at 2 Hz, depth per camera frame ≤ 10 Hz); building one never changes robot-core's state.
"""

from __future__ import annotations

import numpy as np

from robot_core.mapping import OCCUPANCY_GRID, PLANNING_GRID
from robot_core.messages import ArrayBlob, DepthPreview, MapUpdate, NavStatus
from robot_core.runtime.core import RobotCore

#: Depth preview size (pixels): a quarter of the camera's 320 × 240 in each direction.
PREVIEW_SHAPE = (60, 80)
MAX_TRAIL_POINTS = 600


def map_update(core: RobotCore, seq: int = 0) -> MapUpdate | None:
    """The current maps, or None when the robot has no world model."""
    world = core.world
    if world is None:
        return None
    report = world.last_report
    normal, offset = (0.0, 0.0, 1.0), 0.0
    if report is not None:
        n = report.floor_world.normal
        normal, offset = (float(n[0]), float(n[1]), float(n[2])), float(report.floor_world.offset_m)
    return MapUpdate(
        stamp_s=core.now_s,
        seq=seq,
        robot_id=core.config.robot_id,
        version=world.version,
        occupancy=world.snapshot.occupancy_blob
        or ArrayBlob.from_array(world.occupancy_states(), compress=True),
        occupancy_resolution_m=OCCUPANCY_GRID.resolution_m,
        planning=world.snapshot.planning_blob
        or ArrayBlob.from_array(world.planning_map(), compress=True),
        planning_resolution_m=PLANNING_GRID.resolution_m,
        floor_found=bool(report is not None and report.floor_found),
        floor_normal=normal,
        floor_offset_m=offset,
    )


def nav_status(core: RobotCore, seq: int = 0) -> NavStatus:
    nav = core.navigator
    mission = core.mission
    exploration = core.explore.exploration
    trail = list(nav.trail)
    if len(trail) > MAX_TRAIL_POINTS:
        step = len(trail) / MAX_TRAIL_POINTS
        trail = [trail[int(i * step)] for i in range(MAX_TRAIL_POINTS)] + [trail[-1]]
    return NavStatus(
        stamp_s=core.now_s,
        seq=seq,
        robot_id=core.config.robot_id,
        status=nav.state.value,
        detail=nav.detail,
        goal_xy_m=nav.goal_xy,
        path_xy_m=nav.path_xy,
        path_length_m=round(nav.path_length_m, 3),
        replans=nav.replans,
        route_changes=nav.route_changes,
        trail_xy_m=tuple((round(x, 3), round(y, 3)) for x, y in trail),
        mission_waypoints_xy_m=mission.waypoints if mission else (),
        mission_index=mission.index if mission else -1,
        mission_loop=mission.loop if mission else False,
        mission_laps=mission.laps if mission else 0,
        mission_visited=tuple(mission.visited[-100:]) if mission else (),
        exploring=core.explore.active,
        explore_detail=exploration.detail if exploration else "",
        explore_goals=exploration.goals if exploration else 0,
        explore_frontiers=exploration.frontiers_left if exploration else 0,
        known_free_m2=round(exploration.known_free_m2, 2) if exploration else 0.0,
    )


def depth_preview(core: RobotCore, seq: int = 0) -> DepthPreview | None:
    """The last depth image, shrunk and quantised, or None when there is none."""
    world = core.world
    if world is None or world.last_depth is None:
        return None
    cam = world.config.camera
    depth = np.nan_to_num(world.last_depth, nan=0.0, posinf=0.0, neginf=0.0)
    h, w = depth.shape
    ph, pw = PREVIEW_SHAPE
    small = depth[:: max(1, h // ph), :: max(1, w // pw)][:ph, :pw]
    lo, hi = cam.min_range_m, cam.max_range_m
    valid = (small >= lo) & (small <= hi)
    scaled = np.where(valid, 1.0 + 254.0 * (small - lo) / (hi - lo), 0.0)
    return DepthPreview(
        stamp_s=core.now_s,
        seq=seq,
        robot_id=core.config.robot_id,
        image=ArrayBlob.from_array(scaled.astype(np.uint8)),
        min_range_m=lo,
        max_range_m=hi,
    )
