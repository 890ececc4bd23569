"""Floor fit by RANSOP (thesis 2.6, Algorithm 1, parameters of Table 4.1), vectorized.

RANSOP draws ``validation_points`` points once, then ``sample_sets`` random 3-point samples;
each sample's plane costs, per validation point, its distance when below
``distance_threshold_m`` and ``penalty_m`` otherwise, plus ``angle_weight_m_per_rad`` times its
angle to the prior normal (the floor implied by the camera's known mount and the IMU).
Algorithm 1 computes the height difference to the prior but does not add it to the cost; so
``height_weight`` defaults to 0. The cheapest sample wins. Table 4.1 leaves the threshold,
penalty and angle weight unstated; the defaults below are ours.

Success needs one sample of three floor points: with inlier ratio ``p`` (Eq. 2.4) that is a
trial of probability ``p³``, and over ``n`` sample sets ``P(y ≥ 1) = 1 − (1 − p³)ⁿ`` by the
binomial law of Eq. 2.5 (:func:`sample_success_probability`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_core.errors import ConfigError
from robot_core.perception.plane import (
    FloatArray,
    NoFloor,
    Plane,
    PlaneFit,
    fit_sample,
    random_triples,
    refine_plane,
    triple_planes,
)


@dataclass(frozen=True)
class RansopConfig:
    """RANSOP floor fit; Table 4.1: 45 sample sets of 3 points, 50 validation points.

    The thesis raised ``sample_sets`` to 1000 for its cluttered Test 3 (success 72 % → 99 %).
    """

    sample_sets: int = 45
    validation_points: int = 50
    distance_threshold_m: float = 0.05
    penalty_m: float = 0.05
    angle_weight_m_per_rad: float = 0.5
    height_weight: float = 0.0
    min_validation_inliers: int = 10
    """Fewer validation points near the best plane than this → no floor in the frame."""
    min_points: int = 40
    max_fit_points: int = 2304
    refine: bool = True
    """Refit the winner by least squares on the fit points near it (not in the thesis; it
    removes the 3-point sample's noise)."""

    def __post_init__(self) -> None:
        if self.sample_sets < 1 or self.validation_points < 1:
            raise ConfigError("ransop.sample_sets and ransop.validation_points must be >= 1")
        if self.distance_threshold_m <= 0 or self.penalty_m < 0:
            raise ConfigError("ransop.distance_threshold_m must be > 0 and penalty_m >= 0")
        if self.angle_weight_m_per_rad < 0 or self.height_weight < 0:
            raise ConfigError("ransop weights must be >= 0")
        if not 0 <= self.min_validation_inliers <= self.validation_points:
            raise ConfigError("ransop.min_validation_inliers must be in [0, validation_points]")
        if self.min_points < 3 or self.max_fit_points < self.min_points:
            raise ConfigError("ransop.min_points must be >= 3 and <= max_fit_points")


def sample_success_probability(
    inlier_ratio: float, sample_sets: int, sample_size: int = 3
) -> float:
    """``P(y ≥ 1)`` of Eq. 2.5: at least one all-inlier sample among ``sample_sets``."""
    if not 0.0 <= inlier_ratio <= 1.0:
        raise ValueError("inlier_ratio must be in [0, 1]")
    return 1.0 - (1.0 - inlier_ratio**sample_size) ** sample_sets


def fit_floor_ransop(
    points: FloatArray,
    prior: Plane,
    cfg: RansopConfig,
    rng: np.random.Generator,
) -> PlaneFit | NoFloor:
    """The floor plane in the points' frame, guided by ``prior`` (same frame), or NoFloor.

    ``points`` (N, 3) in metres; non-finite rows are ignored. The returned normal points to the
    same side as the prior's.
    """
    pts = fit_sample(points, cfg.max_fit_points, rng)
    used = int(pts.shape[0])
    if used < cfg.min_points:
        return NoFloor(f"{used} points, fewer than {cfg.min_points}", used)
    n_prior = prior.normal / np.linalg.norm(prior.normal)
    validation = pts[rng.integers(0, used, size=cfg.validation_points)]
    idx = random_triples(used, cfg.sample_sets, rng)
    normals, offsets, valid = triple_planes(pts[idx[:, 0]], pts[idx[:, 1]], pts[idx[:, 2]], n_prior)
    dist = np.abs(validation @ normals.T + offsets)  # (V, K)
    near = dist < cfg.distance_threshold_m
    cost = np.where(near, dist, cfg.penalty_m).sum(axis=0)
    angle = np.arccos(np.clip(normals @ n_prior, -1.0, 1.0))
    cost = cost + cfg.angle_weight_m_per_rad * angle
    cost = cost + cfg.height_weight * np.abs(offsets - prior.offset_m)
    cost = np.where(valid, cost, np.inf)
    k = int(np.argmin(cost))
    if not math.isfinite(float(cost[k])):
        return NoFloor("every sample was degenerate", used)
    n_near = int(near[:, k].sum())
    if n_near < cfg.min_validation_inliers:
        return NoFloor(
            f"{n_near} of {cfg.validation_points} validation points on the best plane", used
        )
    plane = Plane(normals[k], float(offsets[k]))
    if cfg.refine:
        plane, inliers = refine_plane(pts, plane, cfg.distance_threshold_m, n_prior)
    else:
        inliers = np.abs(plane.signed_distance(pts)) < cfg.distance_threshold_m
    return PlaneFit(plane, int(inliers.sum()), used, "ransop")
