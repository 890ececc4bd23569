"""The pose filter: odometry grows the uncertainty, a match pulls the pose, the gate refuses."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from robot_core.localisation import (
    FusionConfig,
    MatchResult,
    NoMatch,
    NoMatchReason,
    PoseFilter,
    Update,
    compose,
    inverse,
)
from robot_core.odometry import Pose2

poses = st.builds(
    Pose2,
    st.floats(-5, 5),
    st.floats(-5, 5),
    st.floats(-math.pi + 1e-6, math.pi - 1e-6),
)


@given(poses, poses)
def test_compose_with_the_inverse_is_the_identity(a: Pose2, b: Pose2) -> None:
    back = compose(compose(a, b), inverse(b))
    assert math.isclose(back.x_m, a.x_m, abs_tol=1e-9)
    assert math.isclose(back.y_m, a.y_m, abs_tol=1e-9)
    assert math.isclose(math.remainder(back.yaw_rad - a.yaw_rad, 2 * math.pi), 0, abs_tol=1e-9)


def _match(x: float, y: float, yaw: float, sx: float, sy: float, syaw: float) -> MatchResult:
    return MatchResult(Pose2(x, y, yaw), np.diag([sx**2, sy**2, syaw**2]), 200, 0.9)


def _walked(f: PoseFilter, metres: float) -> Pose2:
    odom = Pose2()
    f.predict(odom)
    for k in range(1, 11):
        odom = Pose2(metres * k / 10, 0.0, 0.0)
        f.predict(odom)
    return odom


def test_uncertainty_grows_with_the_distance_walked() -> None:
    short, long = PoseFilter(), PoseFilter()
    _walked(short, 0.5)
    _walked(long, 2.0)
    assert long.sigma_xy_m > 1.8 * short.sigma_xy_m
    assert long.confidence < short.confidence
    # Control: standing still grows nothing.
    still = PoseFilter()
    for _ in range(10):
        still.predict(Pose2())
    assert still.sigma_xy_m < 0.002


def test_a_confident_match_corrects_the_pose_and_the_correction_carries_on() -> None:
    f = PoseFilter()
    odom = _walked(f, 2.0)  # odometry says 2 m; the robot really walked 1.9 m
    outcome = f.update(odom, _match(1.9, 0.0, 0.0, 0.01, 0.01, 0.005))
    assert outcome is Update.MATCHED
    pose = f.map_pose(odom)
    assert abs(pose.x_m - 1.9) < 0.01
    # The correction (T_map_odom) applies to later odometry too.
    later = f.map_pose(Pose2(2.5, 0.0, 0.0))
    assert abs(later.x_m - 2.4) < 0.01
    assert f.sigma_xy_m < 0.015
    # Plain floats: the pose goes into the state message, whose encoder refuses numpy's
    # (robot-core died on its first matched frame when matching became the default).
    assert all(type(v) is float for v in (pose.x_m, pose.y_m, pose.yaw_rad))
    assert all(type(v) is float for v in (later.x_m, later.y_m, later.yaw_rad))


def test_a_match_that_knows_only_x_keeps_odometry_s_y() -> None:
    f = PoseFilter()
    odom = _walked(f, 2.0)
    f.update(odom, _match(1.9, 0.3, 0.0, 0.01, 2.0, 0.005))  # a wall across x only
    pose = f.map_pose(odom)
    assert abs(pose.x_m - 1.9) < 0.01
    assert abs(pose.y_m) < 0.01  # odometry's y (0) kept, the match's (0.3) ignored


def test_the_gate_refuses_a_far_match_and_widens_after_several() -> None:
    cfg = FusionConfig(refusals_to_widen=3)
    f = PoseFilter(cfg)
    odom = _walked(f, 1.0)
    before = f.sigma_xy_m
    far = _match(1.6, 0.0, 0.0, 0.01, 0.01, 0.005)  # 0.6 m off after 1 m: not plausible
    assert f.update(odom, far) is Update.REFUSED
    assert abs(f.map_pose(odom).x_m - 1.0) < 1e-9
    f.update(odom, far)
    f.update(odom, far)
    assert f.sigma_xy_m > 1.9 * before  # three refusals in a row: maybe lost, look wider


def test_no_match_leaves_odometry_alone() -> None:
    f = PoseFilter()
    odom = _walked(f, 1.0)
    assert f.update(odom, NoMatch(NoMatchReason.FEW_POINTS, 3)) is Update.PREDICTED
    assert f.map_pose(odom) == compose(Pose2(), odom)
