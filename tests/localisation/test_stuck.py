"""Stuck detection: walking odometry with a matched pose that stays is a bump; following is not."""

from __future__ import annotations

import itertools
import math

from robot_core.localisation import BumpCause, StuckConfig, StuckDetector, obstacle_ahead_xy
from robot_core.odometry import Pose2

DT = 0.025


def _run(det: StuckDetector, seconds: float, follows: float, matched: bool = True):
    """Walk +x at 0.1 m/s on odometry; the map pose moves ``follows`` × as far."""
    for k in range(round(seconds / DT)):
        t = k * DT
        odom = Pose2(0.1 * t, 0.0, 0.0)
        pose = Pose2(0.1 * t * follows, 0.0, 0.0)
        bump = det.update(t, True, odom, pose, matched)
        if bump is not None:
            return t, bump
    return None


def test_blocked_robot_is_detected_within_a_second() -> None:
    found = _run(StuckDetector(), 3.0, follows=0.0)
    assert found is not None
    t, bump = found
    assert t <= 1.0
    assert bump.cause is BumpCause.NOT_FOLLOWING
    assert abs(bump.heading_rad) < 1e-9  # the push was along +x
    assert "bumped into something" in bump.describe()


def test_control_a_robot_that_follows_is_not_stuck() -> None:
    assert _run(StuckDetector(), 5.0, follows=0.9) is None


def test_without_matched_frames_it_cannot_tell_and_does_not_guess() -> None:
    assert _run(StuckDetector(), 5.0, follows=0.0, matched=False) is None


def test_standing_still_is_never_stuck() -> None:
    det = StuckDetector()
    for k in range(200):
        assert det.update(k * DT, False, Pose2(), Pose2(), True) is None


def test_off_switch() -> None:
    assert _run(StuckDetector(StuckConfig(enabled=False)), 3.0, follows=0.0) is None


def test_the_obstacle_is_marked_across_the_way_ahead() -> None:
    """The rectangle ahead: mark_width_m across the push, mark_depth_m along it, filled."""
    cfg = StuckConfig()
    pts = obstacle_ahead_xy(Pose2(1.0, 2.0, 0.0), math.pi / 2, cfg)  # pushing towards +y
    xs, ys = [x for x, _ in pts], [y for _, y in pts]
    assert math.isclose(min(ys), 2.0 + cfg.mark_ahead_m)
    assert math.isclose(max(ys) - min(ys), cfg.mark_depth_m)
    assert math.isclose(max(xs) - min(xs), cfg.mark_width_m)
    cells = {(math.floor(x / 0.05), math.floor(y / 0.05)) for x, y in pts}
    assert len(cells) >= (cfg.mark_width_m / 0.05) * (cfg.mark_depth_m / 0.05)  # filled
    line = obstacle_ahead_xy(Pose2(), 0.0, StuckConfig(mark_depth_m=0.0))
    assert {round(x, 6) for x, _ in line} == {round(cfg.mark_ahead_m, 6)}


def test_one_bump_then_quiet_for_the_refractory_time() -> None:
    det = StuckDetector()
    bumps = []
    for k in range(200):  # 5 s walking into a blocked view
        t = k * DT
        bump = det.update(t, True, Pose2(0.1 * t, 0, 0), Pose2(), True, blocked_ahead=True)
        if bump is not None:
            bumps.append(t)
    assert bumps[0] < 0.1
    assert len(bumps) >= 2  # a view that stays blocked bumps again after the quiet time
    gaps = [b - a for a, b in itertools.pairwise(bumps)]
    assert all(g >= StuckConfig().refractory_s - 1e-9 for g in gaps)
    assert bumps[0] == 2 * DT  # the third blocked tick (a one-frame dropout is not a box)


def test_the_bump_carries_the_motion_that_did_not_happen() -> None:
    """Held after 0.5 s of following: odometry's motion past the hold, in the window, is the
    slip robot-core takes back (the tracked pose's own motion is not)."""
    det = StuckDetector()
    bump = None
    for k in range(200):
        t = k * DT
        odom = Pose2(0.1 * t, 0.0, 0.0)
        pose = Pose2(0.1 * min(t, 0.5), 0.0, 0.0)
        bump = det.update(t, True, odom, pose, True)
        if bump is not None:
            break
    assert bump is not None and bump.cause is BumpCause.NOT_FOLLOWING
    sx, sy = bump.slip_xy_m
    assert sy == 0.0
    assert math.isclose(sx, bump.odom_moved_m - bump.map_moved_m, abs_tol=1e-9)
    assert 0.04 <= sx <= 0.08 + 1e-9, sx
