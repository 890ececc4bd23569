"""Scan odometry: frames matched to keyframes follow the truth, not the feet; a held robot whose
odometry walks on stays put on the track, and the stuck cue then fires (blind-zone's case)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from robot_core.localisation import (
    LocalisationConfig,
    LocalisingMapper,
    MatcherConfig,
    ScanOdometry,
    StuckDetector,
)
from robot_core.mapping import DepthMapper
from robot_core.odometry import Pose2
from robot_core.perception import BodyPose
from tests.localisation.test_localiser import PERCEPTION, _depth
from tests.localisation.test_matcher import _room, _scan

MATCHER = MatcherConfig()  # the default: heading from the gyro (odometry), not searched


def _forward(p: Pose2, d: float) -> Pose2:
    return Pose2(p.x_m + d * math.cos(p.yaw_rad), p.y_m + d * math.sin(p.yaw_rad), p.yaw_rad)


def _track(truth_steps: list[float], odom_steps: list[float]) -> tuple[list[Pose2], list[Pose2]]:
    """Frames of the synthetic room seen from the truth, odometry stepping its own way; the
    track's poses and the truths."""
    track = ScanOdometry(MATCHER)
    truth = odom = Pose2(-0.5, -0.2, 0.25)
    poses, truths = [], []
    for k, (dt, do) in enumerate(zip(truth_steps, odom_steps, strict=True)):
        truth, odom = _forward(truth, dt), _forward(odom, do)
        step = track.update(_scan(_room(), truth, seed=k, fov_rad=1.0), odom)
        poses.append(step.pose)
        truths.append(truth)
    return poses, truths


def _moved(a: Pose2, b: Pose2) -> float:
    return math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)


def test_a_held_robot_stays_put_on_the_track_while_odometry_walks_on() -> None:
    # 1 s walking at 0.1 m/s (frames at 10 Hz), then held for 2 s while the feet walk on.
    poses, truths = _track([0.01] * 10 + [0.0] * 20, [0.01] * 30)
    assert _moved(poses[0], poses[9]) > 0.07  # it walked, and the track saw it
    held = max(_moved(poses[10], p) for p in poses[10:])
    assert held < 0.015, held  # odometry walked 0.2 m meanwhile
    assert _moved(truths[10], truths[-1]) == 0.0


def test_control_a_walking_robot_is_followed_and_odometry_error_is_not() -> None:
    """Odometry over-reads the distance by 10 %; over 1.5 m (several keyframes) the track keeps
    to the truth's motion."""
    poses, truths = _track([0.02] * 75, [0.022] * 75)
    walked = _moved(truths[0], truths[-1])
    tracked = _moved(poses[0], poses[-1])
    assert abs(tracked - walked) < 0.04 * walked, (tracked, walked)  # odometry: 10 % over
    for a, b in zip(poses[1:], poses[:-1], strict=False):
        assert _moved(b, a) < 0.04  # continuous across keyframes: no jump


def test_open_floor_is_not_matched_and_follows_odometry() -> None:
    track = ScanOdometry(MATCHER)
    empty = np.zeros((0, 2))
    steps = [track.update(empty, Pose2(0.01 * k, 0.0, 0.0)) for k in range(5)]
    assert not any(s.matched for s in steps)
    assert steps[-1].pose == Pose2(0.04, 0.0, 0.0)


def _stuck_run(held_after: int) -> tuple[bool, float]:
    """Depth frames of the rendered room through the localiser (matching off, the default):
    walk at 0.1 m/s; from frame ``held_after`` the body stays while odometry walks on. The
    stuck detector is fed as robot-core feeds it (four ticks a frame). Whether it bumped, and
    when (s after the hold)."""
    loc = LocalisingMapper(DepthMapper(PERCEPTION, seed=0), LocalisationConfig())
    detector = StuckDetector(loc.cfg.stuck)
    truth = odom = BodyPose(x_m=-0.6, y_m=0.2)
    for k in range(30):
        if k < held_after:
            truth = dataclasses.replace(truth, x_m=truth.x_m + 0.01)
        odom = dataclasses.replace(odom, x_m=odom.x_m + 0.01)
        loc.process(_depth(truth), odom)
        report = loc.last
        assert report.frame_odom is not None
        assert report.track_pose is not None
        matched, pose = report.track_matched, report.track_pose
        for tick in range(4):
            t = k * 0.1 + tick * 0.025
            if detector.update(t, True, report.frame_odom, pose, matched) is not None:
                return True, t - held_after * 0.1
    return False, math.nan


def test_held_in_the_rendered_room_the_stuck_cue_fires_within_a_second() -> None:
    bumped, after_s = _stuck_run(held_after=12)
    assert bumped and 0.0 <= after_s <= 1.0, after_s


def test_control_walking_in_the_rendered_room_never_bumps() -> None:
    bumped, _ = _stuck_run(held_after=30)
    assert not bumped


def test_walking_beside_a_wall_the_track_says_it_cannot_tell() -> None:
    """One long wall beside the path: the view's ends are the field of view's edge and the
    camera's range, which move with the body, so the track stands still while the body walks
    (the false bumps of explore seed 2); its steps say they are not informative. Control:
    the same walk in the room (corners in view) is informative and followed."""
    wall = np.stack([np.linspace(-5.0, 10.0, 751), np.full(751, -0.9)], axis=1)
    for scene, pose, expect_informative in (
        (wall, Pose2(0.0, 0.0, 0.0), False),
        (_room(), Pose2(-0.5, -0.2, 0.0), True),
    ):
        track = ScanOdometry(MATCHER)
        steps = []
        for k in range(9):
            steps.append(track.update(_scan(scene, pose, seed=k, fov_rad=1.0), pose))
            pose = _forward(pose, 0.01)
        walked = steps[3:]  # ≥ 2 cm from the keyframe
        assert all(s.matched for s in walked)
        assert all(s.informative == expect_informative for s in walked), expect_informative
        if not expect_informative:  # what it guards against: the track lags the body
            assert _moved(steps[0].pose, steps[-1].pose) < 0.75 * 0.08  # 0.048 m of 0.08
