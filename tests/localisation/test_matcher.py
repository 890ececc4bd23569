"""The correlative matcher on a synthetic map: finds a shifted, turned scan; says when it cannot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_core.localisation import (
    MatcherConfig,
    MatchResult,
    NoMatch,
    NoMatchReason,
    likelihood_field,
    mapped_points,
    match_scan,
    scan_radius_m,
    thin_points,
)
from robot_core.mapping import OCCUPANCY_GRID as GRID
from robot_core.odometry import Pose2

CFG = MatcherConfig(window_yaw_rad=math.radians(5.0))
"""With the heading searched (the default keeps the gyro's heading)."""


def _wall(a: tuple[float, float], b: tuple[float, float], step: float = 0.02) -> np.ndarray:
    n = max(2, int(math.dist(a, b) / step))
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.asarray(a) * (1 - t) + np.asarray(b) * t


def _room() -> np.ndarray:
    """A 4 m × 3 m room with a box in it (world xy of its outline)."""
    return np.concatenate(
        [
            _wall((-2.0, -1.5), (2.0, -1.5)),
            _wall((2.0, -1.5), (2.0, 1.5)),
            _wall((2.0, 1.5), (-2.0, 1.5)),
            _wall((-2.0, 1.5), (-2.0, -1.5)),
            _wall((1.0, 0.6), (1.3, 0.6)),
            _wall((1.3, 0.6), (1.3, 0.9)),
        ]
    )


def _occupied(points: np.ndarray) -> np.ndarray:
    occ = np.zeros(GRID.shape, dtype=bool)
    cells, inside = GRID.world_to_cell(points)
    occ[cells[inside, 0], cells[inside, 1]] = True
    return occ


def _scan(points: np.ndarray, pose: Pose2, seed: int = 0, fov_rad: float = 1.0) -> np.ndarray:
    """Body-frame points of ``points`` a camera at ``pose`` sees (0.8–3.5 m, ±fov/2)."""
    rel = points - np.array([pose.x_m, pose.y_m])
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    body = rel @ np.array([[c, -s], [s, c]])
    r = np.linalg.norm(body, axis=1)
    keep = (r > 0.8) & (r < 3.5) & (np.abs(np.arctan2(body[:, 1], body[:, 0])) < fov_rad / 2)
    rng = np.random.default_rng(seed)
    return thin_points(body[keep] + rng.normal(0.0, 0.01, (int(keep.sum()), 2)), GRID, 300)


def _match(occ: np.ndarray, scan: np.ndarray, prior: Pose2, cfg: MatcherConfig = CFG):
    field = likelihood_field(occ, GRID, cfg, (prior.x_m, prior.y_m), scan_radius_m(scan, cfg))
    return match_scan(field, scan, prior, cfg)


@pytest.mark.parametrize("seed", range(5))
def test_finds_the_true_pose_from_an_offset_prediction(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    truth = Pose2(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), 0.3)
    scan = _scan(_room(), truth, seed, fov_rad=1.6)  # a corner in view: x, y and yaw known
    prior = Pose2(truth.x_m + 0.12, truth.y_m - 0.09, truth.yaw_rad + math.radians(3.5))
    result = _match(_occupied(_room()), scan, prior)
    assert isinstance(result, MatchResult)
    # Within half a map cell's diagonal (the map knows a wall only to its 5 cm cell) + noise.
    assert math.hypot(result.pose.x_m - truth.x_m, result.pose.y_m - truth.y_m) < 0.045
    assert abs(result.pose.yaw_rad - truth.yaw_rad) < math.radians(1.0)
    assert result.inlier_ratio > 0.8
    # Control: the prediction itself is 15 cm off, which the match removed.
    assert math.hypot(prior.x_m - truth.x_m, prior.y_m - truth.y_m) > 0.14


def test_control_a_window_too_small_cannot_recover_the_offset() -> None:
    truth = Pose2(0.0, 0.0, 0.3)
    scan = _scan(_room(), truth, fov_rad=1.6)
    prior = Pose2(0.15, -0.12, 0.3)
    tiny = MatcherConfig(window_xy_m=0.05, window_yaw_rad=0.0, min_inlier_ratio=0.0)
    result = _match(_occupied(_room()), scan, prior, tiny)
    assert isinstance(result, MatchResult)
    assert math.hypot(result.pose.x_m - truth.x_m, result.pose.y_m - truth.y_m) > 0.08


def test_the_default_matches_the_heading_too() -> None:
    truth = Pose2(0.1, -0.1, 0.3)
    scan = _scan(_room(), truth, fov_rad=1.6)
    prior = Pose2(truth.x_m + 0.1, truth.y_m + 0.08, truth.yaw_rad + math.radians(1.5))
    result = _match(_occupied(_room()), scan, prior, MatcherConfig())
    assert isinstance(result, MatchResult)
    # Toward the truth, as far as the window's likelihood is sharp (the rest is the fusion's:
    # the covariance says how well the heading is known).
    assert abs(math.degrees(result.pose.yaw_rad - truth.yaw_rad)) < 1.5 - 0.3
    assert result.covariance[2, 2] < math.radians(3.0) ** 2
    # Control: with the yaw window shut the heading stays the prior's, 1.5° off.
    shut = _match(_occupied(_room()), scan, prior, MatcherConfig(window_yaw_rad=0.0))
    assert isinstance(shut, MatchResult)
    assert math.isclose(shut.pose.yaw_rad, prior.yaw_rad, abs_tol=1e-6)


def test_a_shut_yaw_window_matches_x_and_y_only_and_says_nothing_of_the_heading() -> None:
    truth = Pose2(0.1, -0.1, 0.3)
    scan = _scan(_room(), truth, fov_rad=1.6)
    prior = Pose2(truth.x_m + 0.1, truth.y_m + 0.08, truth.yaw_rad)
    result = _match(_occupied(_room()), scan, prior, MatcherConfig(window_yaw_rad=0.0))
    assert isinstance(result, MatchResult)
    assert math.hypot(result.pose.x_m - truth.x_m, result.pose.y_m - truth.y_m) < 0.045
    assert math.isclose(result.pose.yaw_rad, prior.yaw_rad, abs_tol=1e-6)
    assert result.covariance[2, 2] >= 1e5


def test_one_wall_is_certain_across_it_and_uncertain_along_it() -> None:
    wall = _wall((2.0, -3.0), (2.0, 3.0))
    truth = Pose2(0.0, 0.0, 0.0)
    no_floor = MatcherConfig(window_yaw_rad=math.radians(5.0), floor_sigma_xy_m=0.0)
    result = _match(_occupied(wall), _scan(wall, truth), Pose2(0.05, 0.05, 0.0), no_floor)
    assert isinstance(result, MatchResult)
    sx, sy = math.sqrt(result.covariance[0, 0]), math.sqrt(result.covariance[1, 1])
    assert abs(result.pose.x_m - truth.x_m) <= 0.03  # across the wall: found (to its cell)
    assert sy > 4 * sx  # along it: the match does not know, and says so
    assert sy > 0.08


def test_too_few_points_or_too_little_map_is_no_match() -> None:
    occ = _occupied(_room())
    few = _scan(_room(), Pose2(0.0, 0.0, 0.0))[:10]
    result = _match(occ, few, Pose2())
    assert isinstance(result, NoMatch) and result.reason is NoMatchReason.FEW_POINTS
    scan = _scan(_room(), Pose2(0.0, 0.0, 0.0))
    empty = np.zeros(GRID.shape, dtype=bool)
    result = _match(empty, scan, Pose2())
    assert isinstance(result, NoMatch) and result.reason is NoMatchReason.FEW_MAP_CELLS


def test_a_scan_of_something_else_is_a_poor_fit() -> None:
    occ = _occupied(_room())
    # A scan of a diagonal wall the map does not have.
    other = _scan(_wall((1.5, -1.0), (3.0, 1.0)), Pose2())
    result = _match(occ, other, Pose2())
    assert isinstance(result, NoMatch) and result.reason is NoMatchReason.POOR_FIT


def test_field_crop_matches_the_whole_grid_field() -> None:
    occ = _occupied(_room())
    whole = likelihood_field(occ, GRID, CFG)
    crop = likelihood_field(occ, GRID, CFG, (0.3, -0.2), 2.0)
    pts = np.array([[0.312, -0.207], [1.912, 0.412], [-1.213, -1.462]])
    a = whole.log_likelihood.ravel()[
        np.ravel_multi_index(
            np.floor(whole.to_cells(pts)).astype(int).T, whole.log_likelihood.shape
        )
    ]
    b = crop.log_likelihood.ravel()[
        np.ravel_multi_index(np.floor(crop.to_cells(pts)).astype(int).T, crop.log_likelihood.shape)
    ]
    np.testing.assert_allclose(a, b, atol=0.05)


def test_thinning_keeps_each_cells_mean_in_the_order_the_cells_were_first_hit() -> None:
    res = GRID.resolution_m
    # Two cells: the first hit at its left edge, then its right; the second cell in between.
    pts = np.array(
        [
            [0.2 * res, 0.5 * res],
            [1.5 * res, 0.5 * res],
            [0.8 * res, 0.5 * res],
            [1.5 * res, 0.7 * res],
        ]
    )
    thinned = thin_points(pts, GRID, 300)
    np.testing.assert_allclose(thinned, [[0.5 * res, 0.5 * res], [1.5 * res, 0.6 * res]])
    # Control: the first point of each cell is what it kept before, a fifth of a cell off.
    assert abs(thinned[0, 0] - pts[0, 0]) > 0.25 * res


def test_thinning_to_at_most_max_points_drops_nan_and_keeps_empty_empty() -> None:
    rng = np.random.default_rng(0)
    pts = rng.uniform(-2.0, 2.0, (5000, 2))
    pts[::7] = np.nan
    thinned = thin_points(pts, GRID, 300)
    assert thinned.shape == (300, 2) and np.isfinite(thinned).all()
    assert thin_points(np.zeros((0, 2)), GRID, 300).shape == (0, 2)


def test_thinning_can_keep_each_cells_first_point_and_refuses_other_choices() -> None:
    res = GRID.resolution_m
    pts = np.array([[0.2 * res, 0.5 * res], [1.5 * res, 0.5 * res], [0.8 * res, 0.5 * res]])
    np.testing.assert_allclose(thin_points(pts, GRID, 300, keep="first"), pts[:2])
    with pytest.raises(ValueError, match="keep"):
        thin_points(pts, GRID, 300, keep="median")


def _square(cx: float, cy: float, side: float) -> np.ndarray:
    h = side / 2.0
    corners = [(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)]
    return np.concatenate([_wall(corners[i], corners[(i + 1) % 4]) for i in range(4)])


def _seen_cells(pose: Pose2, fov_rad: float) -> np.ndarray:
    """The cells a frame at ``pose`` observed (its rays' wedge, 0.3–3.5 m)."""
    n = GRID.size_cells
    centres = GRID.min_m + (np.indices((n, n)).reshape(2, -1).T + 0.5) * GRID.resolution_m
    rel = centres - np.array([pose.x_m, pose.y_m])
    bearing = np.arctan2(rel[:, 1], rel[:, 0]) - pose.yaw_rad
    bearing = np.arctan2(np.sin(bearing), np.cos(bearing))
    r = np.linalg.norm(rel, axis=1)
    return np.asarray(((r > 0.3) & (r < 3.5) & (np.abs(bearing) < fov_rad / 2)).reshape(n, n))


def test_points_beyond_the_mapped_view_do_not_pull_the_heading_back() -> None:
    """Turned 30° in place in a sparse box field, a frame half on new ground: matched with its
    unmapped points, the heading lags (the map's edge pulls them back: the control); matched
    with the mapped ones only, it does not. Twenty noisy frames, the prior the true pose."""
    boxes = [_square(2.2, 0.9, 0.4), _square(1.6, -0.5, 0.3), _square(1.2, 1.6, 0.3)]
    scene = np.concatenate([*boxes, _wall((3.0, -2.0), (3.0, 3.0))])
    fov, start, turned = 1.0, Pose2(0.0, 0.0, 0.0), Pose2(0.0, 0.0, math.radians(30.0))
    seen = _seen_cells(start, fov)
    cfg = MatcherConfig()  # the default window: ±2°
    lag_all, lag_mapped = [], []
    for seed in range(20):
        occ = _occupied(_scan(scene, start, seed, fov))
        scan = _scan(scene, turned, seed + 100, fov)
        mapped = mapped_points(scan, turned, seen, GRID)
        assert 0.5 * len(scan) < len(mapped) < 0.9 * len(scan)  # half on new ground
        for points, lags in ((scan, lag_all), (mapped, lag_mapped)):
            result = _match(occ, points, turned, cfg)
            assert isinstance(result, MatchResult)
            lags.append(math.degrees(result.pose.yaw_rad - turned.yaw_rad))
    assert np.mean(lag_all) < -0.4  # control: −0.57° measured
    assert abs(np.mean(lag_mapped)) < 0.3  # +0.17° measured


def test_mapped_points_keeps_those_in_observed_cells_at_the_prior() -> None:
    observed = np.zeros(GRID.shape, dtype=bool)
    (cell,), _ = GRID.world_to_cell([(1.0, 1.0)])
    observed[cell[0], cell[1]] = True
    prior = Pose2(1.0, 0.0, math.pi / 2)  # body x is world y
    pts = np.array([[1.0, 0.0], [0.0, 1.0], [50.0, 0.0]])  # → (1, 1) kept; (0, 0); off grid
    kept = mapped_points(pts, prior, observed, GRID)
    assert kept.tolist() == [[1.0, 0.0]]
