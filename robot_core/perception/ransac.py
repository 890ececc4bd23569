"""Floor fit by RANSAC (thesis 2.5, parameters of Table 4.2), vectorized over hypotheses.

Table 4.2 names the parameters of the classic Fischler–Bolles loop: nPoints (40), nIterations
(10), threshold (0.05 m), nNearby (20). The thesis extracted several planes one after another
(two, then four for its cluttered Test 3) and took the floor among them. Here, per plane:
``iterations`` hypotheses, each the plane through a minimal 3-point sample; the one of least
truncated cost (every point's distance, capped at ``threshold_m``: MSAC's loss, linear) wins if
at least ``min_nearby`` points lie within ``threshold_m``; it is refit by least squares on its
close points until that set stops changing, and its inliers are removed. Up to
``max_planes`` planes; the floor is the *lowest* plane (median height of its inliers along
``up``) whose normal lies within ``max_tilt_deg`` of ``up`` (of planes within ``threshold_m``
of the lowest, the one of least truncated cost over the whole sample). ``min_points`` is the
smallest cloud worth fitting (the thesis's "smallest number of points required").

Table 4.2's names and descriptions are word for word those of Tim Zaman's ``ransac_tim.m``
(MATLAB, 2010), so the thesis most likely ran that: it ranks hypotheses by the summed absolute
fit error of their consensus sets (our cost is that, with outliers priced at the threshold),
not by the sets' size, which at a 5 cm threshold lets a plane through the floor and the feet of
boxes beat the floor in clutter. Unlike it, our hypotheses are minimal 3-point samples
(``ransac_tim.m`` fits each to ``nPoints`` = 40 random points; ours keeps 40 as the smallest
cloud worth fitting).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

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
class RansacConfig:
    """RANSAC floor fit; defaults are Table 4.2 plus the thesis's four planes (Test 3)."""

    min_points: int = 40
    iterations: int = 10
    threshold_m: float = 0.05
    min_nearby: int = 20
    max_planes: int = 4
    max_tilt_deg: float = 20.0
    """A plane is a floor candidate when its normal is within this angle of ``up``."""
    max_fit_points: int = 2304
    """Fit on at most this many random points (48×48, the thesis's decimated cloud)."""

    def __post_init__(self) -> None:
        if self.min_points < 3:
            raise ConfigError("ransac.min_points must be >= 3")
        if self.iterations < 1 or self.max_planes < 1:
            raise ConfigError("ransac.iterations and ransac.max_planes must be >= 1")
        if self.threshold_m <= 0:
            raise ConfigError("ransac.threshold_m must be > 0")
        if self.min_nearby < 1:
            raise ConfigError("ransac.min_nearby must be >= 1")
        if not 0 < self.max_tilt_deg <= 90:
            raise ConfigError("ransac.max_tilt_deg must be in (0, 90]")
        if self.max_fit_points < self.min_points:
            raise ConfigError("ransac.max_fit_points must be >= ransac.min_points")


def _best_plane(
    pts: FloatArray, cfg: RansacConfig, up: FloatArray, rng: np.random.Generator
) -> tuple[Plane, npt.NDArray[np.bool_]] | None:
    """The best of ``cfg.iterations`` 3-point hypotheses, refit; with its inlier mask."""
    idx = random_triples(pts.shape[0], cfg.iterations, rng)
    normals, offsets, valid = triple_planes(pts[idx[:, 0]], pts[idx[:, 1]], pts[idx[:, 2]], up)
    if not valid.any():
        return None
    dist = np.abs(pts @ normals.T + offsets)  # (M, K)
    counts = (dist < cfg.threshold_m).sum(axis=0)
    # Each hypothesis costs the sum of its points' distances, each capped at the threshold
    # (MSAC's truncated loss, linear): the fit error of the consensus set plus a fixed price
    # per outlier. A plane through floor and box bottoms that gathers a few more points within
    # 5 cm than the floor loses to the floor, whose points lie on it.
    cost = np.minimum(dist, cfg.threshold_m).sum(axis=0)
    cost = np.where(valid & (counts >= cfg.min_nearby + 3), cost, np.inf)
    k = int(np.argmin(cost))
    if not np.isfinite(cost[k]):
        return None
    return refine_plane(pts, Plane(normals[k], float(offsets[k])), cfg.threshold_m, up)


def fit_floor_ransac(
    points: FloatArray,
    cfg: RansacConfig,
    rng: np.random.Generator,
    up: tuple[float, float, float] = (0.0, 0.0, 1.0),
) -> PlaneFit | NoFloor:
    """The floor plane in the points' frame, or :class:`NoFloor` saying why there is none.

    ``points`` (N, 3) in metres; non-finite rows are ignored. ``up`` is the direction the floor
    normal should roughly have (in the level frame: +z); the returned normal points along it.
    """
    pts = fit_sample(points, cfg.max_fit_points, rng)
    used = int(pts.shape[0])
    if used < cfg.min_points:
        return NoFloor(f"{used} points, fewer than {cfg.min_points}", used)
    up_v = np.asarray(up, dtype=np.float64)
    up_v = up_v / np.linalg.norm(up_v)
    cos_tilt = math.cos(math.radians(cfg.max_tilt_deg))
    # (median inlier height, inliers, truncated cost over the whole sample, plane)
    candidates: list[tuple[float, int, float, Plane]] = []
    remaining = pts
    for _ in range(cfg.max_planes):
        if remaining.shape[0] < max(3, cfg.min_nearby + 3):
            break
        found = _best_plane(remaining, cfg, up_v, rng)
        if found is None:
            break
        plane, inliers = found
        if float(plane.normal @ up_v) >= cos_tilt:
            height = float(np.median(remaining[inliers] @ up_v))
            cost = float(np.minimum(np.abs(plane.signed_distance(pts)), cfg.threshold_m).sum())
            candidates.append((height, int(inliers.sum()), cost, plane))
        remaining = remaining[~inliers]
    if not candidates:
        return NoFloor("no plane within the tilt limit of up", used)
    # The floor is the lowest level plane; of planes about as low (a split floor, or a plane
    # through floor and box feet found before the floor took part of it) the one of least
    # truncated cost over the whole sample, the hypotheses' own criterion.
    lowest = min(c[0] for c in candidates)
    _, count, _, plane = min(
        (c for c in candidates if c[0] <= lowest + cfg.threshold_m), key=lambda c: c[2]
    )
    return PlaneFit(plane, count, used, "ransac")
