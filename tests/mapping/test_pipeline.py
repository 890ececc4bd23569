"""Depth frame → map: geometry lands in the right cells; bad frames never crash the loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_core.mapping import (
    OCCUPANCY_GRID,
    PLANNING_GRID,
    CellState,
    DepthMapper,
    PerceptionConfig,
    PlanCell,
)
from robot_core.perception import BodyPose, FloorConfig, NoFloor, PlaneFit
from robot_core.perception.synthetic_depth import Box, render_depth

BOX = Box((1.825, 0.325, 0.15), (0.1, 0.1, 0.15))  # faces mid-cell, not on cell edges


def frame(mapper: DepthMapper, pose: BodyPose, boxes=(BOX,)) -> np.ndarray:
    cam = mapper.cfg.camera
    return render_depth(cam, pose.T_world_body() @ cam.T_body_camera(), boxes)


def state_at(mapper: DepthMapper, x: float, y: float) -> CellState:
    c, _ = OCCUPANCY_GRID.world_to_cell([[x, y]])
    return CellState(mapper.map.states()[c[0, 0], c[0, 1]])


@pytest.mark.parametrize("method", ["ransac", "ransop"])
@pytest.mark.parametrize(
    "pose", [BodyPose(), BodyPose(x_m=-1.0, y_m=1.2, yaw_rad=-math.pi / 2, roll_rad=0.03)]
)
def test_a_box_lands_in_its_world_cells(method, pose):
    mapper = DepthMapper(PerceptionConfig(floor=FloorConfig(method=method)), seed=1)
    box = BOX
    if pose.yaw_rad != 0.0:  # put the same box in front of the turned robot
        box = Box((pose.x_m + 0.325, pose.y_m - 1.825, 0.15), (0.1, 0.1, 0.15))
    report = mapper.process(frame(mapper, pose, (box,)), pose)
    assert isinstance(report.floor, PlaneFit)
    assert report.floor_world.angle_to(report.floor_world.horizontal()) < math.radians(0.5)
    bx, by, _ = box.center_m
    face = (bx - 0.09, by) if pose.yaw_rad == 0 else (bx, by + 0.09)  # just inside the face
    assert state_at(mapper, *face) == CellState.OCCUPIED
    occupied_xy = OCCUPANCY_GRID.cell_to_world(np.argwhere(mapper.map.occupied()))
    assert len(occupied_xy) > 0
    assert np.all(np.abs(occupied_xy - (bx, by)) <= 0.1 + 0.05 + 1e-9)  # only the box
    plan = mapper.planning_map()
    c, _ = PLANNING_GRID.world_to_cell([[bx, by]])
    assert plan[c[0, 0], c[0, 1]] in (PlanCell.OBSTACLE, PlanCell.MARGIN)
    # The floor between the robot and the box (2 m ahead of it, beyond the blind zone) is free.
    ahead = np.array([math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)])
    fx, fy = np.array([pose.x_m, pose.y_m]) + 1.2 * ahead - 0.4 * ahead[::-1] * [-1, 1]
    assert state_at(mapper, fx, fy) == CellState.FREE


def test_an_obstacle_in_the_blind_zone_stays_in_the_map():
    mapper = DepthMapper(seed=2)
    for x in np.arange(0.0, 1.3, 0.1):  # walk towards the box until it is < 0.5 m away
        pose = BodyPose(x_m=float(x))
        mapper.process(frame(mapper, pose), pose)
    assert 1.725 - (1.2 + 0.13) < 0.5
    assert state_at(mapper, 1.74, 0.325) == CellState.OCCUPIED


def test_bad_frames_never_crash_and_keep_the_last_good_floor():
    mapper = DepthMapper(seed=3)
    pose = BodyPose()
    good = mapper.process(frame(mapper, pose), pose)
    assert good.floor_found
    snapshot = mapper.map.log_odds.copy()
    h, w = 240, 320
    nan = np.full((h, w), np.nan, dtype=np.float32)
    inf = np.full((h, w), np.inf, dtype=np.float32)
    zeros = np.zeros((h, w), dtype=np.float32)
    for bad in (nan, inf, zeros):
        report = mapper.process(bad, pose)
        assert isinstance(report.floor, NoFloor)
        assert report.floor_world.offset_m == pytest.approx(good.floor_world.offset_m)
        assert report.stats.hits == 0
    np.testing.assert_array_equal(mapper.map.log_odds, snapshot)
    noisy = frame(mapper, pose)
    noisy[::7, ::5] = np.nan
    noisy[1::9, ::3] = np.inf
    assert mapper.process(noisy, pose).floor_found
    skipped = mapper.process(noisy, BodyPose(x_m=float("nan")))
    assert skipped.skipped and skipped.stats.points == 0
    with pytest.raises(ValueError):
        mapper.process(np.zeros((10, 10)), pose)


def test_decimated_cloud_gives_the_same_obstacle():
    full = DepthMapper(seed=4)
    dec = DepthMapper(PerceptionConfig(decimation=5), seed=4)
    pose = BodyPose()
    full.process(frame(full, pose), pose)
    dec.process(frame(dec, pose), pose)
    for mapper in (full, dec):
        assert state_at(mapper, 1.74, 0.325) == CellState.OCCUPIED
        xy = OCCUPANCY_GRID.cell_to_world(np.argwhere(mapper.map.occupied()))
        assert np.all(np.abs(xy - (1.825, 0.325)) <= 0.1 + 0.05 + 1e-9)
