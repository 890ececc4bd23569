"""Correlative scan matching of one frame's obstacle points against the occupancy map.

The map's occupied cells become a *likelihood field* (Thrun's beam-end model): each cell holds
``log(ε + (1 − ε) exp(−d² / 2σ²))`` with ``d`` its distance to the nearest occupied cell. A
scan's score at a candidate pose is the sum of the field under its points. The search is
Olson's correlative matcher (ICRA 2009) over a small window around the odometry prediction:
every yaw step × every whole-cell shift, then a finer search (bilinear field) around the best.
The covariance comes from the scores of the whole window (each candidate weighted by its
likelihood), so a scan of one straight wall is certain across the wall and uncertain along
it — the fusion then keeps odometry along the wall.

Pure: plain arrays in, a typed :class:`MatchResult` (or :class:`NoMatch` with its reason) out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import cv2
import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.mapping.grid import GridSpec
from robot_core.odometry import Pose2

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class MatcherConfig:
    """Search window, steps and the likelihood model of the correlative matcher."""

    window_xy_m: float = 0.20
    """Half width of the translation window around the prediction (m)."""
    window_yaw_rad: float = 0.035
    """Half width of the yaw window (rad, ≈ 2°: five 1° steps, then the quarter-step search
    around the best; matched at every frame, the heading is rarely off by more than a
    degree, and each step costs as much as the whole x-y search). 0: the heading is not
    matched and stays the gyro's; a match then corrects x and y only and says nothing about
    the heading. The
    gyro's heading drifts by degrees over a few minutes, from its z-bias estimate (docs/
    localisation.md, "Why the pose drifts"). Until the scan was thinned to cell means, the
    matched heading lagged the true turn by ≈ 2 % of the angle turned, so this was 0."""
    yaw_step_rad: float = math.radians(1.0)
    """Coarse yaw step; the translation's coarse step is one map cell."""
    fine_steps: int = 2
    """The fine search tries ``2 · fine_steps + 1`` values per axis at a quarter coarse step."""
    sigma_m: float = 0.05
    """Standard deviation of the likelihood field (a point's distance to an occupied cell)."""
    outlier_weight: float = 0.1
    """ε: the likelihood floor of a point far from every occupied cell (a new obstacle)."""
    max_points: int = 300
    """Points kept per frame (one per map cell, then evenly thinned)."""
    min_points: int = 15
    """Fewer obstacle points (one per map cell) than this: too little structure to match."""
    min_map_cells: int = 40
    """Fewer occupied map cells within reach of the scan: too little map to match against."""
    effective_points: float = 10.0
    """How many of a scan's points count as independent for the covariance (neighbouring
    points of one wall are correlated; using all of them would make the match overconfident)."""
    floor_sigma_xy_m: float = 0.04
    """Added (in quadrature) to every match's position standard deviation: matched to the
    map it built itself, in the simulated room the matcher's position wandered ≈ 2–5 cm from
    the truth while the robot turned in place, where odometry stayed within 3 mm; so a
    match moves the pose much only where odometry is far off (a slip, a bump)."""
    min_inlier_ratio: float = 0.35
    """A best match with fewer points within 2σ of an occupied cell is refused."""
    mapped_points_only: bool = True
    """Match only the points that fall in cells earlier frames observed
    (:func:`mapped_points`); fewer than ``min_points`` of them: no match (the view is new)."""

    def __post_init__(self) -> None:
        if self.window_xy_m <= 0 or self.window_yaw_rad < 0 or self.yaw_step_rad <= 0:
            raise ConfigError("localisation.matcher: windows and yaw step must be positive")
        if self.fine_steps < 0 or self.sigma_m <= 0 or not 0 < self.outlier_weight < 1:
            raise ConfigError(
                "localisation.matcher: need fine_steps >= 0, sigma_m > 0, 0 < outlier_weight < 1"
            )
        if not 0 < self.min_points <= self.max_points or self.min_map_cells < 1:
            raise ConfigError("localisation.matcher: need 0 < min_points <= max_points")
        if self.floor_sigma_xy_m < 0:
            raise ConfigError("localisation.matcher.floor_sigma_xy_m must be >= 0")
        if self.effective_points <= 0 or not 0 <= self.min_inlier_ratio <= 1:
            raise ConfigError("localisation.matcher: bad effective_points or min_inlier_ratio")


NO_INFORMATION_VAR = 1e6
"""The variance a match reports for what it did not measure (the heading, unsearched)."""


class NoMatchReason(Enum):
    """Why a frame was not matched (the pose then stays on odometry)."""

    FEW_POINTS = "too little structure in view"
    FEW_MAP_CELLS = "too little map near the robot yet"
    POOR_FIT = "the scan does not fit the map"
    NEW_VIEW = "too little of the view was mapped before"


@dataclass(frozen=True)
class NoMatch:
    reason: NoMatchReason
    points: int


@dataclass(frozen=True, eq=False)
class MatchResult:
    """The best pose of the scan in the map, its covariance (x, y, yaw) and its fit."""

    pose: Pose2
    covariance: FloatArray
    points: int
    inlier_ratio: float
    """Share of the points within 2σ of an occupied cell at the best pose."""


@dataclass(frozen=True, eq=False)
class LikelihoodField:
    """The field on a square crop of the map: ``log_likelihood[i, j]`` is map cell
    ``(i0 + i, j0 + j)``; ``distance_m`` is the plain distance to the nearest occupied cell."""

    resolution_m: float
    min_xy_m: tuple[float, float]
    """World coordinates of the crop's lower corner."""
    log_likelihood: npt.NDArray[np.float32]
    distance_m: npt.NDArray[np.float32]
    occupied_cells: int
    """Occupied cells inside the crop."""
    nearest_xy_m: npt.NDArray[np.float64] | None = None
    """Per crop cell (S, S, 2): where the hits of its nearest occupied cell lie on average
    (their centroid, not the cell centre), when the map's hit centroids were given. The map
    knows a wall to its 5 cm cell; the centroid knows it to the hits' noise."""
    sigma_m: float = 0.05
    outlier_weight: float = 0.1

    def to_cells(self, xy_m: FloatArray) -> FloatArray:
        """Continuous crop cell coordinates of world points (..., 2)."""
        return np.asarray((xy_m - np.asarray(self.min_xy_m)) * (1.0 / self.resolution_m))

    def distance_at(self, xy_m: FloatArray) -> FloatArray:
        """Distance (m) of world points (..., 2) to the nearest occupied cell (its hits'
        centroid when known; else bilinear between cell centres)."""
        if self.nearest_xy_m is None:
            return _bilinear(self.distance_m, self.to_cells(xy_m))
        size = self.nearest_xy_m.shape[0]
        cells = np.floor(self.to_cells(xy_m)).astype(np.intp)
        np.clip(cells, 0, size - 1, out=cells)
        q = self.nearest_xy_m[cells[..., 0], cells[..., 1]]
        return np.asarray(np.sqrt(np.square(xy_m - q).sum(axis=-1)))

    def score_at(self, xy_m: FloatArray) -> FloatArray:
        """Log-likelihood of world points (..., 2)."""
        if self.nearest_xy_m is None:
            return _bilinear(self.log_likelihood, self.to_cells(xy_m))
        d = self.distance_at(xy_m)
        eps = self.outlier_weight
        return np.asarray(np.log(eps + (1.0 - eps) * np.exp(-np.square(d) / (2 * self.sigma_m**2))))


@dataclass(frozen=True, eq=False)
class HitCentroids:
    """Per map cell the sum (N·N, 2) and count (N·N,) of the obstacle hits that fell in it."""

    size_cells: int
    hit_sum: FloatArray
    hit_count: FloatArray

    def at(self, cells: npt.NDArray[np.intp]) -> FloatArray:
        """Centroids (K, 2) of cells (K, 2) as (ix, iy); NaN where no hit fell."""
        flat = cells[:, 0] * self.size_cells + cells[:, 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.asarray(self.hit_sum[flat] / self.hit_count[flat, None])


def likelihood_field(
    occupied: npt.NDArray[np.bool_],
    grid: GridSpec,
    cfg: MatcherConfig,
    centre_xy_m: tuple[float, float] = (0.0, 0.0),
    radius_m: float | None = None,
    centroids: HitCentroids | None = None,
) -> LikelihoodField:
    """The field of an occupancy grid's occupied mask (``occupied[ix, iy]``) on the square of
    half width ``radius_m`` around ``centre_xy_m`` (the whole grid when None). Cells of the
    square outside the grid count as free. ``centroids``: the mean of each cell's hits, used
    instead of the cell centre where known."""
    n = grid.size_cells
    res = grid.resolution_m
    if radius_m is None:
        i0 = j0 = 0
        size = n
    else:
        (c,), _ = grid.world_to_cell([centre_xy_m])
        r = math.ceil(radius_m / res) + 2
        i0, j0, size = int(c[0]) - r, int(c[1]) - r, 2 * r + 1
    crop = np.zeros((size, size), dtype=bool)
    a0, a1 = max(i0, 0), min(i0 + size, n)
    b0, b1 = max(j0, 0), min(j0 + size, n)
    if a0 < a1 and b0 < b1:
        crop[a0 - i0 : a1 - i0, b0 - j0 : b1 - j0] = occupied[a0:a1, b0:b1]
    count = int(crop.sum())
    nearest: npt.NDArray[np.float64] | None = None
    if count == 0:
        dist = np.full(crop.shape, np.inf, dtype=np.float32)
    elif centroids is None:
        free = np.ascontiguousarray((~crop).astype(np.uint8))
        dist = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_5) * np.float32(res)
    else:
        free = np.ascontiguousarray((~crop).astype(np.uint8))
        raw, raw_labels = cv2.distanceTransformWithLabels(
            free, cv2.DIST_L2, cv2.DIST_MASK_5, labelType=cv2.DIST_LABEL_PIXEL
        )
        dist = np.asarray(raw, dtype=np.float32) * np.float32(res)
        labels = np.asarray(raw_labels, dtype=np.intp)
        # Labels number the occupied pixels in raster order, from 1.
        occ_cells = np.argwhere(crop)
        grid_cells = occ_cells + np.array([i0, j0])
        where = centroids.at(grid_cells)
        centres = grid.min_m + (grid_cells + 0.5) * res
        where = np.where(np.isfinite(where), where, centres)
        nearest = where[np.clip(labels, 1, None) - 1]
    eps = np.float32(cfg.outlier_weight)
    inv_two_var = np.float32(1.0 / (2.0 * cfg.sigma_m**2))
    with np.errstate(over="ignore"):
        like = np.exp(-np.square(dist) * inv_two_var)
    log_like = np.log(eps + (np.float32(1.0) - eps) * like).astype(np.float32)
    corner = (grid.min_m + i0 * res, grid.min_m + j0 * res)
    return LikelihoodField(
        res,
        corner,
        log_like,
        dist.astype(np.float32),
        count,
        nearest,
        cfg.sigma_m,
        cfg.outlier_weight,
    )


def thin_points(
    points_xy: FloatArray, grid: GridSpec, max_points: int, keep: str = "mean"
) -> FloatArray:
    """One point per map cell, in the order the cells were first hit, then evenly thinned
    to at most ``max_points``. ``keep="mean"``: the mean of the cell's points; ``"first"``:
    its first point.

    The mean is what the map match needs, like the map's hit centroids the scan is matched
    to. The first point of a cell in pixel order sits to one side of it (the leftmost column
    that hit it): matched to centroids, it pulled every match's heading clockwise by
    0.3-0.5° (docs/localisation.md, "Why the pose drifts"). The stuck cue's frame-to-keyframe
    track, which matches points to points, keeps the first: with the mean its cue fired
    three times as often in ``explore`` (docs/localisation.md)."""
    if keep not in ("mean", "first"):
        raise ValueError(f"thin_points: keep must be 'mean' or 'first', not {keep!r}")
    pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if pts.shape[0] == 0:
        return pts
    keys = np.floor(pts / grid.resolution_m).astype(np.int64)
    _, first, inverse = np.unique(
        keys[:, 0] * 1_000_003 + keys[:, 1], return_index=True, return_inverse=True
    )
    order = np.argsort(first)
    if keep == "first":
        pts = pts[first[order]]
    else:
        inverse = inverse.ravel()
        count = np.bincount(inverse)
        means = np.stack(
            [np.bincount(inverse, pts[:, 0]) / count, np.bincount(inverse, pts[:, 1]) / count],
            axis=1,
        )
        pts = means[order]
    if pts.shape[0] > max_points:
        pts = pts[np.linspace(0, pts.shape[0] - 1, max_points).astype(np.intp)]
    return pts


def mapped_points(
    points_body_xy: FloatArray,
    prior: Pose2,
    observed: npt.NDArray[np.bool_],
    grid: GridSpec,
) -> FloatArray:
    """The scan's points (body frame) that fall, at the prior pose, in map cells some earlier
    frame observed (``observed[ix, iy]``: hit or crossed by a ray, whatever the verdict).

    A point where the map knows nothing cannot tell a good pose from a bad one, but matched
    it does harm: it scores the outlier floor wherever it lands except on the mapped end of
    the structure it continues, so a view that sweeps onto new ground is pulled back onto the
    old. Turning in place in a sparse box field that lagged the matched heading 17° behind
    the gyro in one turn (docs/localisation.md, "The map's edge pulls the heading back")."""
    pts = np.asarray(points_body_xy, dtype=np.float64).reshape(-1, 2)
    if pts.shape[0] == 0:
        return pts
    world = _rotate(pts, prior.yaw_rad) + np.array([prior.x_m, prior.y_m])
    cells, inside = grid.world_to_cell(world)
    keep = inside & observed[cells[:, 0], cells[:, 1]]
    return pts[keep]


def _rotate(points: FloatArray, yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.asarray(points @ np.array([[c, s], [-s, c]]))


def _bilinear(values: npt.NDArray[np.float32], cells: FloatArray) -> FloatArray:
    """``values`` sampled at continuous cell coordinates (..., 2) (centres at i + 0.5)."""
    n0, n1 = values.shape
    u = cells[..., 0] - 0.5
    v = cells[..., 1] - 0.5
    i = np.clip(np.floor(u).astype(np.intp), 0, n0 - 2)
    j = np.clip(np.floor(v).astype(np.intp), 0, n1 - 2)
    fu = np.clip(u - i, 0.0, 1.0)
    fv = np.clip(v - j, 0.0, 1.0)
    a = values[i, j]
    b = values[i + 1, j]
    c = values[i, j + 1]
    d = values[i + 1, j + 1]
    return np.asarray((a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv)


def scan_radius_m(points_body_xy: FloatArray, cfg: MatcherConfig) -> float:
    """The half width of the field crop a scan needs: its reach plus the search window."""
    pts = np.asarray(points_body_xy, dtype=np.float64).reshape(-1, 2)
    reach = float(np.max(np.linalg.norm(pts, axis=1))) if pts.shape[0] else 0.0
    return reach + cfg.window_xy_m + 2.0 * cfg.sigma_m


def match_scan(
    field: LikelihoodField, points_body_xy: FloatArray, prior: Pose2, cfg: MatcherConfig
) -> MatchResult | NoMatch:
    """The pose near ``prior`` that puts the scan's points (body frame, level, metres) on the
    map's occupied cells best. ``field`` must cover the scan around ``prior``
    (:func:`likelihood_field` with :func:`scan_radius_m`)."""
    pts = np.asarray(points_body_xy, dtype=np.float64).reshape(-1, 2)
    if pts.shape[0] < cfg.min_points:
        return NoMatch(NoMatchReason.FEW_POINTS, int(pts.shape[0]))
    if field.occupied_cells < cfg.min_map_cells:
        return NoMatch(NoMatchReason.FEW_MAP_CELLS, int(pts.shape[0]))
    res = field.resolution_m
    lf = field.log_likelihood
    size = lf.shape[0]
    # --- coarse: every yaw step × every whole-cell shift (nearest-cell lookups) -------------
    k = max(1, round(cfg.window_xy_m / res))
    offsets = np.arange(-k, k + 1)
    m = max(0, round(cfg.window_yaw_rad / cfg.yaw_step_rad))
    yaws = prior.yaw_rad + cfg.yaw_step_rad * np.arange(-m, m + 1)
    gx, gy = np.meshgrid(offsets, offsets, indexing="ij")
    ox, oy = gx.ravel(), gy.ravel()
    origin = np.array([prior.x_m, prior.y_m])
    c, s = np.cos(yaws), np.sin(yaws)
    rotated = np.stack(
        [
            c[:, None] * pts[None, :, 0] - s[:, None] * pts[None, :, 1],
            s[:, None] * pts[None, :, 0] + c[:, None] * pts[None, :, 1],
        ],
        axis=-1,
    )  # (yaws, N, 2)
    if field.nearest_xy_m is not None:
        shift_xy = np.stack([ox, oy], axis=1) * res  # (shifts, 2)
        placed = (rotated + origin)[:, None, :, :] + shift_xy[None, :, None, :]
        scores = field.score_at(placed).sum(axis=2)  # (yaws, shifts)
    else:
        base = np.floor(field.to_cells(rotated + origin)).astype(np.intp)
        # Points beyond the crop (none when it was made for this scan) read its edge.
        np.clip(base, k, size - 1 - k, out=base)
        index = (base[..., 0] * size + base[..., 1])[:, None, :] + (ox * size + oy)[None, :, None]
        scores = lf.ravel()[index].sum(axis=2)  # (yaws, shifts)
    best_a, best_o = np.unravel_index(int(np.argmax(scores)), scores.shape)
    # --- covariance of the window's likelihood (Olson, eq. 15–17) ---------------------------
    temperature = pts.shape[0] / cfg.effective_points
    w = np.exp((scores - scores.max()) / temperature).ravel()
    w /= w.sum()
    cand = np.stack(
        [
            np.broadcast_to(prior.x_m + ox[None, :] * res, scores.shape).ravel(),
            np.broadcast_to(prior.y_m + oy[None, :] * res, scores.shape).ravel(),
            np.broadcast_to(yaws[:, None], scores.shape).ravel(),
        ],
        axis=1,
    )
    mean = w @ cand
    centred = cand - mean
    cov = (centred * w[:, None]).T @ centred
    # The search's own resolution is a floor of what it can know (uniform over a step).
    cov += np.diag([res**2 / 12.0, res**2 / 12.0, cfg.yaw_step_rad**2 / 12.0])
    if m == 0:  # the heading was not searched: the match knows nothing about it
        cov[2, :] = 0.0
        cov[:, 2] = 0.0
        cov[2, 2] = NO_INFORMATION_VAR
    # --- fine: a quarter step around the best, bilinear field -------------------------------
    bx = prior.x_m + float(ox[best_o]) * res
    by = prior.y_m + float(oy[best_o]) * res
    byaw = float(yaws[best_a])
    steps = np.arange(-cfg.fine_steps, cfg.fine_steps + 1) / 4.0
    fine_yaws = byaw + (steps * cfg.yaw_step_rad if m > 0 else np.zeros(1))
    c, s = np.cos(fine_yaws), np.sin(fine_yaws)
    rotated = np.stack(
        [
            c[:, None] * pts[None, :, 0] - s[:, None] * pts[None, :, 1],
            s[:, None] * pts[None, :, 0] + c[:, None] * pts[None, :, 1],
        ],
        axis=-1,
    )  # (yaws, N, 2)
    fx, fy = np.meshgrid(bx + steps * res, by + steps * res, indexing="ij")
    shifts = np.stack([fx.ravel(), fy.ravel()], axis=1)  # (shifts, 2)
    fine = field.score_at(rotated[:, None, :, :] + shifts[None, :, None, :]).sum(axis=2)
    ia, io = np.unravel_index(int(np.argmax(fine)), fine.shape)
    x, y, yaw = float(shifts[io, 0]), float(shifts[io, 1]), float(fine_yaws[ia])
    world = _rotate(pts, yaw) + np.array([x, y])
    dist = field.distance_at(world)
    inliers = float(np.mean(dist <= 2.0 * cfg.sigma_m))
    if inliers < cfg.min_inlier_ratio:
        return NoMatch(NoMatchReason.POOR_FIT, int(pts.shape[0]))
    x, y, yaw = _towards_mean(np.array([x, y, yaw]), mean, cov, cfg)
    yaw = math.atan2(math.sin(yaw), math.cos(yaw)) if m > 0 else prior.yaw_rad
    reported = cov.copy()
    reported[0, 0] += cfg.floor_sigma_xy_m**2
    reported[1, 1] += cfg.floor_sigma_xy_m**2
    return MatchResult(Pose2(x, y, yaw), reported, int(pts.shape[0]), inliers)


def _towards_mean(
    best: FloatArray, mean: FloatArray, cov: FloatArray, cfg: MatcherConfig
) -> tuple[float, float, float]:
    """The best pose where the window's likelihood is peaked, its mean where it is flat.

    Along a direction the scan does not constrain (a corridor's axis) the best score is
    wherever noise puts it, often the window's edge; fused frame after frame, that would walk
    the pose along the wall. The mean of a flat likelihood is the prediction, which is what
    the fusion should keep there. Each principal direction of the xy covariance blends from
    the best (variance within a map cell's) to the mean (variance much larger)."""
    sharp_xy = cfg.sigma_m**2 / 4.0
    values, vectors = np.linalg.eigh(cov[:2, :2])
    d = best[:2] - mean[:2]
    xy = mean[:2].copy()
    for lam, e in zip(values, vectors.T, strict=True):
        xy += min(1.0, sharp_xy / max(float(lam), 1e-12)) * float(e @ d) * e
    sharp_yaw = cfg.yaw_step_rad**2
    w_yaw = min(1.0, sharp_yaw / max(float(cov[2, 2]), 1e-12))
    yaw = float(mean[2] + w_yaw * math.remainder(float(best[2] - mean[2]), 2 * math.pi))
    return float(xy[0]), float(xy[1]), yaw


__all__ = [
    "HitCentroids",
    "LikelihoodField",
    "MatchResult",
    "MatcherConfig",
    "NoMatch",
    "NoMatchReason",
    "likelihood_field",
    "mapped_points",
    "match_scan",
    "scan_radius_m",
    "thin_points",
]
