"""RANSAC and RANSOP on synthetic clouds: success rates against the binomial law (Eq. 2.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_core.errors import ConfigError
from robot_core.perception import (
    FloorConfig,
    FloorTracker,
    NoFloor,
    Plane,
    PlaneFit,
    RansacConfig,
    RansopConfig,
    fit_floor,
    fit_floor_ransac,
    fit_floor_ransop,
    sample_success_probability,
)

FLOOR = Plane.horizontal(0.0)


def cloud(n: int, inlier_ratio: float, rng: np.random.Generator) -> np.ndarray:
    """Floor points on z = 0 and outliers scattered 0.2–1.5 m above it (never near it)."""
    n_in = round(n * inlier_ratio)
    pts = np.empty((n, 3))
    pts[:, 0] = rng.uniform(0.8, 3.5, n)
    pts[:, 1] = rng.uniform(-1.5, 1.5, n)
    pts[:n_in, 2] = 0.0
    pts[n_in:, 2] = rng.uniform(0.2, 1.5, n - n_in)
    return pts


def success(result: PlaneFit | NoFloor, truth: Plane = FLOOR) -> bool:
    return (
        isinstance(result, PlaneFit)
        and result.plane.angle_to(truth) < math.radians(2.0)
        and abs(result.plane.offset_m - truth.offset_m) < 0.02
    )


def binomial_band(p: float, trials: int) -> float:
    return 4.0 * math.sqrt(p * (1.0 - p) / trials) + 0.01


@pytest.mark.parametrize(("ratio", "sets"), [(0.5, 10), (0.6, 5), (0.35, 45)])
def test_ransop_success_matches_eq_2_5(ratio, sets):
    rng = np.random.default_rng(1)
    cfg = RansopConfig(sample_sets=sets, min_validation_inliers=5)
    trials = 300
    hits = sum(
        success(fit_floor_ransop(cloud(1000, ratio, rng), FLOOR, cfg, rng)) for _ in range(trials)
    )
    expected = sample_success_probability(ratio, sets)
    assert abs(hits / trials - expected) < binomial_band(expected, trials), (hits, expected)


@pytest.mark.parametrize(("ratio", "iterations"), [(0.5, 10), (0.7, 3)])
def test_ransac_single_plane_success_matches_eq_2_5(ratio, iterations):
    rng = np.random.default_rng(2)
    cfg = RansacConfig(iterations=iterations, max_planes=1)
    trials = 300
    hits = sum(success(fit_floor_ransac(cloud(1000, ratio, rng), cfg, rng)) for _ in range(trials))
    expected = sample_success_probability(ratio, iterations)
    # Eq. 2.5 is the chance of an all-floor triple; the refit that follows (until its set stops
    # changing) also brings some mixed hypotheses down onto the floor, so it is a lower bound.
    assert hits / trials > expected - binomial_band(expected, trials), (hits, expected)


def test_binomial_estimate_values():
    assert sample_success_probability(1.0, 1) == 1.0
    assert sample_success_probability(0.0, 1000) == 0.0
    assert sample_success_probability(0.5, 45) == pytest.approx(1 - 0.875**45)
    with pytest.raises(ValueError):
        sample_success_probability(1.5, 3)


def wall_and_floor(rng: np.random.Generator, noise_m: float = 0.0) -> np.ndarray:
    """Thesis Test 1: floor z = 0 in front, a wall x = 2.5 behind it; tilted truth below."""
    floor = cloud(1200, 1.0, rng)
    floor = floor[floor[:, 0] < 2.5]
    wall = np.column_stack(
        [np.full(900, 2.5), rng.uniform(-1.5, 1.5, 900), rng.uniform(0.0, 1.2, 900)]
    )
    pts = np.vstack([floor, wall])
    return pts + rng.normal(scale=noise_m, size=pts.shape)


@pytest.mark.parametrize("method", ["ransac", "ransop"])
def test_wall_and_floor_is_found_with_the_thesis_parameters(method):
    rng = np.random.default_rng(3)
    cfg = FloorConfig(method=method)
    ok = sum(success(fit_floor(wall_and_floor(rng, 0.005), FLOOR, cfg, rng)) for _ in range(50))
    assert ok >= 48


def test_tilted_floor_is_recovered_accurately():
    rng = np.random.default_rng(4)
    R = np.array(
        [[math.cos(0.05), 0, math.sin(0.05)], [0, 1, 0], [-math.sin(0.05), 0, math.cos(0.05)]]
    )
    t = np.array([0.0, 0.0, 0.03])
    pts = wall_and_floor(rng) @ R.T + t
    truth = FLOOR.transformed(R, t)
    for result in (
        fit_floor_ransac(pts, RansacConfig(iterations=50), rng),
        fit_floor_ransop(pts, FLOOR, RansopConfig(sample_sets=200), rng),
    ):
        assert isinstance(result, PlaneFit)
        assert result.plane.angle_to(truth) < math.radians(0.05)
        assert abs(result.plane.offset_m - truth.offset_m) < 1e-3
        assert result.plane.normal[2] > 0  # oriented up


def test_frames_without_a_floor_are_reported_not_raised():
    rng = np.random.default_rng(5)
    wall = np.column_stack([np.full(800, 2.0), rng.uniform(-1, 1, 800), rng.uniform(0, 1, 800)])
    nan_cloud = np.full((500, 3), np.nan)
    mixed = cloud(600, 0.8, rng)
    mixed[::3] = np.inf
    for method in ("ransac", "ransop"):
        cfg = FloorConfig(method=method)
        assert isinstance(fit_floor(wall, FLOOR, cfg, rng), NoFloor)
        assert isinstance(fit_floor(np.empty((0, 3)), FLOOR, cfg, rng), NoFloor)
        assert isinstance(fit_floor(nan_cloud, FLOOR, cfg, rng), NoFloor)
        assert isinstance(fit_floor(cloud(20, 1.0, rng), FLOOR, cfg, rng), NoFloor)
        assert success(fit_floor(mixed, FLOOR, cfg, rng))
    # A table top 0.3 m up is a plane, but not the floor the mount implies.
    table = cloud(800, 1.0, rng) + np.array([0.0, 0.0, 0.3])
    assert isinstance(fit_floor(table, FLOOR, FloorConfig(method="ransop"), rng), NoFloor)


def test_tracker_keeps_the_last_good_plane_then_the_prior():
    tracker = FloorTracker(FLOOR)
    assert tracker.update(NoFloor("empty")) is tracker.prior
    good = Plane(np.array([0.0, 0.01, 1.0]) / math.hypot(0.01, 1.0), -0.01)
    assert tracker.update(PlaneFit(good, 100, 200, "ransac")) is good
    assert tracker.update(NoFloor("empty")) is good
    tracker.reset()
    assert tracker.update(NoFloor("empty")) is tracker.prior


def test_configs_carry_the_thesis_tables_and_refuse_nonsense():
    assert (RansopConfig().sample_sets, RansopConfig().validation_points) == (45, 50)
    r = RansacConfig()
    assert (r.min_points, r.iterations, r.threshold_m, r.min_nearby) == (40, 10, 0.05, 20)
    with pytest.raises(ConfigError):
        RansacConfig(threshold_m=0.0)
    with pytest.raises(ConfigError):
        RansopConfig(sample_sets=0)
    with pytest.raises(ConfigError):
        FloorConfig(method="lsq")  # type: ignore[arg-type]
