"""Depth frames of a room with drifting odometry: the map pose stays on the truth, the map sharp."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from robot_core.localisation import LocalisationConfig, LocalisationStatus, LocalisingMapper
from robot_core.mapping import DepthMapper, PerceptionConfig
from robot_core.odometry import Pose2
from robot_core.perception import BodyPose
from robot_core.perception.floor import FloorConfig
from robot_core.perception.synthetic_depth import Box, render_depth

# The mount/IMU floor (no RANSOP fit) and every 2nd pixel: the test is about the pose, and
# the machine's 2 cores are shared.
PERCEPTION = PerceptionConfig(floor=FloorConfig(method="prior"), decimation=2)
CAMERA = PERCEPTION.camera
T_BODY_CAMERA = CAMERA.T_body_camera()

#: A 4 m × 3 m room (walls 0.3 m high) with two boxes.
ROOM = (  # wall faces off the map's cell boundaries, as a real room's are
    Box((0.0, 1.613, 0.15), (2.5, 0.1, 0.15)),
    Box((0.0, -1.588, 0.15), (2.5, 0.1, 0.15)),
    Box((2.612, 0.0, 0.15), (0.1, 1.6, 0.15)),
    Box((-2.111, 0.0, 0.15), (0.1, 1.6, 0.15)),
    Box((1.2, 0.7, 0.1), (0.15, 0.15, 0.1)),
    Box((0.9, -0.8, 0.1), (0.2, 0.1, 0.1)),
)


def _depth(truth: BodyPose) -> np.ndarray:
    return render_depth(CAMERA, truth.T_world_body() @ T_BODY_CAMERA, ROOM)


@functools.cache
def _walk(enabled: bool) -> tuple[LocalisingMapper, list[float], BodyPose, BodyPose]:
    """Turn on the spot, then walk 1.2 m towards the far wall (x = 2.51); odometry over-reads
    distance by 8 % and
    turns by 1.5 % too much. Returns the localiser, the errors per frame, the last truth and
    the last odometry pose."""
    cfg = LocalisationConfig(enabled=enabled, matching=True)
    loc = LocalisingMapper(DepthMapper(PERCEPTION, seed=0), cfg)
    errors: list[float] = []
    truth = odom = BodyPose()
    steps = [(0.0, 0.0, math.radians(6.0))] * 10 + [(0.0, 0.0, -math.radians(6.0))] * 10
    steps += [(0.05, 0.0, 0.0)] * 24
    for dx, _dy, dyaw in steps:
        c, s = math.cos(truth.yaw_rad), math.sin(truth.yaw_rad)
        truth = dataclasses.replace(
            truth, x_m=truth.x_m + c * dx, y_m=truth.y_m + s * dx, yaw_rad=truth.yaw_rad + dyaw
        )
        c, s = math.cos(odom.yaw_rad), math.sin(odom.yaw_rad)
        odom = dataclasses.replace(
            odom,
            x_m=odom.x_m + c * dx * 1.08,
            y_m=odom.y_m + s * dx * 1.08,
            yaw_rad=odom.yaw_rad + dyaw,
        )
        loc.process(_depth(truth), odom)
        pose = loc.last.map_pose(_pose2(odom))
        errors.append(math.hypot(pose.x_m - truth.x_m, pose.y_m - truth.y_m))
    return loc, errors, truth, odom


def _pose2(p: BodyPose) -> Pose2:
    return Pose2(p.x_m, p.y_m, p.yaw_rad)


def test_localised_pose_follows_the_truth_while_odometry_drifts() -> None:
    loc, errors, truth, odom = _walk(True)
    odom_error = math.hypot(odom.x_m - truth.x_m, odom.y_m - truth.y_m)
    assert odom_error > 0.09  # the control: odometry alone is ~10 cm off after 1.2 m
    assert errors[-1] < 0.04, errors
    assert max(errors) < 0.05
    assert loc.last.status is LocalisationStatus.MATCHED
    assert loc.last.confident


def test_control_localisation_off_keeps_the_odometry_error() -> None:
    loc, errors, _truth, _odom = _walk(False)
    assert loc.last.status is LocalisationStatus.OFF
    assert errors[-1] > 0.09


def test_the_map_built_on_the_corrected_pose_is_sharper() -> None:
    """The far wall (x = 2.51) ends up in fewer, truer cells with localisation than without."""

    def wall_spread(loc: LocalisingMapper) -> float:
        occ = np.argwhere(loc.mapper.map.occupied())
        xy = loc.mapper.map.grid.cell_to_world(occ)
        near = xy[(np.abs(xy[:, 1]) < 1.0) & (xy[:, 0] > 2.1)]
        return float(np.abs(near[:, 0] - 2.512).mean())

    on, *_ = _walk(True)
    off, *_ = _walk(False)
    assert wall_spread(on) < 0.04
    assert wall_spread(off) > wall_spread(on) + 0.02


def test_open_floor_leaves_odometry_alone_and_says_so() -> None:
    loc = LocalisingMapper(DepthMapper(PERCEPTION, seed=0), LocalisationConfig(matching=True))
    empty = render_depth(CAMERA, BodyPose().T_world_body() @ T_BODY_CAMERA, ())
    loc.process(empty, BodyPose(x_m=0.3))
    assert loc.last.status is LocalisationStatus.NO_STRUCTURE
    assert loc.last.map_pose(_pose2(BodyPose(x_m=0.3))).x_m == 0.3
