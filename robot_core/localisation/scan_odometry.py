"""Scan odometry: the body's motion from how the walls move in its own view (the stuck cue).

The stuck cue (:mod:`robot_core.localisation.stuck`) needs a pose that does not walk on with
the feet. A match against the map cannot give it while the frames are integrated on odometry
(scan matching off): the walls of a held robot's map walk with its odometry, frame after
frame, and a match against them follows (``blind-zone``, docs/localisation.md). A frame
matched to an *earlier frame* sees the walls stand still, with matching on or off.

:class:`ScanOdometry` chains such matches. The newest *keyframe* is one frame's obstacle
points in its own body frame, turned once into a likelihood field; each later frame is
matched to it (the correlative matcher, from odometry's prediction of the motion since the
keyframe), and its pose is the keyframe's pose composed with the match. Every
``keyframe_frames`` frames, or once the robot is ``keyframe_m`` or ``keyframe_rad`` from the
keyframe, the frame becomes the next keyframe where its match put it, so the track is
continuous. Like any
odometry it drifts; over the stuck cue's 0.8 s window that does not matter, and it never
feeds the map or the pose.

Pure: body-frame points and odometry poses in, a :class:`TrackStep` out; no clock (the
keyframe's age counts frames).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.localisation.fusion import compose, inverse
from robot_core.localisation.matcher import (
    HitCentroids,
    LikelihoodField,
    MatcherConfig,
    MatchResult,
    NoMatch,
    likelihood_field,
    match_scan,
)
from robot_core.mapping.grid import GridSpec
from robot_core.odometry import Pose2

FloatArray = npt.NDArray[np.float64]

__all__ = ["ScanOdometry", "ScanOdometryConfig", "TrackStep"]


@dataclass(frozen=True)
class ScanOdometryConfig:
    keyframe_frames: int = 10
    """A frame becomes the next keyframe once this many frames were matched to the keyframe
    (1 s at the camera's 10 Hz: longer than the stuck cue's window)."""
    keyframe_m: float = 0.3
    """… or once the robot is this far from the keyframe (less of the keyframe in view)."""
    keyframe_rad: float = 0.3
    """… or has turned this much from it."""
    resolution_m: float = 0.05
    """Cell size of a keyframe's likelihood field (the occupancy map's)."""
    window_yaw_rad: float = 0.0
    """The track's own yaw window, in place of the matcher's (0: the track keeps the gyro's
    heading, exact to a fraction of a degree over its 0.8 s window; the map match searches
    the heading, ``localisation.matcher.window_yaw_rad``)."""
    max_sigma_along_m: float = 0.07
    """A match to the keyframe says whether the body moved only if its standard deviation
    along odometry's motion since the keyframe is at most this (m; the matcher's 4 cm floor
    included). Walking beside a wall seen at a grazing angle, the view's ends are the edge
    of the field of view and the camera's range, which move with the body: such a match
    holds the track still while the body walks on (σ along the motion 0.08-0.13 m, against
    0.045-0.06 m in ``blind-zone``'s room; docs/localisation.md)."""

    def __post_init__(self) -> None:
        if min(self.keyframe_frames, self.keyframe_m, self.keyframe_rad, self.resolution_m) <= 0:
            raise ConfigError("localisation.scan_odometry: every value must be > 0")
        if not self.max_sigma_along_m > 0:
            raise ConfigError("localisation.scan_odometry.max_sigma_along_m must be > 0")
        if not self.window_yaw_rad >= 0:
            raise ConfigError("localisation.scan_odometry.window_yaw_rad must be >= 0")


@dataclass(frozen=True)
class TrackStep:
    """One frame on the track: its pose, and whether a match placed it (else odometry did)."""

    pose: Pose2
    matched: bool
    match: MatchResult | NoMatch | None
    """The match to the keyframe (None: this frame started the track)."""
    informative: bool = False
    """Matched, and the match pins the body along the way odometry says it moved (its
    standard deviation there at most ``max_sigma_along_m``): only then may the stuck cue
    read the track's standing still as the body's."""


@dataclass(eq=False)
class _Keyframe:
    field: LikelihoodField
    pose: Pose2
    """Its pose on the track."""
    odom: Pose2
    """Its odometry pose."""
    frames: int = 0
    """Frames matched to it so far."""


def keyframe_field(
    points_body_xy: FloatArray, matcher: MatcherConfig, resolution_m: float
) -> LikelihoodField:
    """The likelihood field of one frame's points (its body frame), on a grid centred on the
    body that reaches past them by the matcher's window; the points' own positions (not the
    cell centres) are where its walls are."""
    pts = np.asarray(points_body_xy, dtype=np.float64).reshape(-1, 2)
    reach = float(np.max(np.abs(pts))) if pts.shape[0] else 0.0
    half = reach + matcher.window_xy_m + 3.0 * matcher.sigma_m
    grid = GridSpec(2 * math.ceil(half / resolution_m) + 2, resolution_m)
    n = grid.size_cells
    cells, inside = grid.world_to_cell(pts)
    cells, pts = cells[inside], pts[inside]
    occupied = np.zeros(grid.shape, dtype=bool)
    occupied[cells[:, 0], cells[:, 1]] = True
    flat = grid.flat_index(cells)
    hit_sum: FloatArray = np.stack(
        [np.bincount(flat, weights=pts[:, k], minlength=n * n) for k in (0, 1)], axis=1
    ).astype(np.float64)
    hit_count = np.bincount(flat, minlength=n * n).astype(np.float64)
    return likelihood_field(occupied, grid, matcher, centroids=HitCentroids(n, hit_sum, hit_count))


class ScanOdometry:
    """The track of frames matched to keyframes (see the module's docstring)."""

    def __init__(self, matcher: MatcherConfig, cfg: ScanOdometryConfig | None = None) -> None:
        self.cfg = cfg if cfg is not None else ScanOdometryConfig()
        self.matcher = dataclasses.replace(matcher, window_yaw_rad=self.cfg.window_yaw_rad)
        self._key: _Keyframe | None = None

    def reset(self) -> None:
        self._key = None

    def update(self, points_body_xy: FloatArray, odom: Pose2) -> TrackStep:
        """One frame: its level obstacle points in the body frame, and its odometry pose."""
        key = self._key
        if key is None:
            self._new_key(points_body_xy, odom, odom)
            return TrackStep(odom, False, None)
        # Odometry's motion since the keyframe, in the keyframe's body frame: the prior.
        prior = compose(inverse(key.odom), odom)
        match = match_scan(key.field, points_body_xy, prior, self.matcher)
        rel = match.pose if isinstance(match, MatchResult) else prior
        pose = compose(key.pose, rel)
        key.frames += 1
        cfg = self.cfg
        if (
            key.frames >= cfg.keyframe_frames
            or key.field.occupied_cells < self.matcher.min_map_cells  # too little to match
            or math.hypot(rel.x_m, rel.y_m) >= cfg.keyframe_m
            or abs(rel.yaw_rad) >= cfg.keyframe_rad
        ):
            self._new_key(points_body_xy, pose, odom)
        informative = (
            isinstance(match, MatchResult)
            and _sigma_along_m(match.covariance, prior) <= cfg.max_sigma_along_m
        )
        return TrackStep(pose, isinstance(match, MatchResult), match, informative)

    def _new_key(self, points: FloatArray, pose: Pose2, odom: Pose2) -> None:
        field = keyframe_field(points, self.matcher, self.cfg.resolution_m)
        self._key = _Keyframe(field, pose, odom)


def _sigma_along_m(covariance: FloatArray, prior: Pose2) -> float:
    """A match's position standard deviation along the prior's translation (its worst
    direction while the prior has hardly moved)."""
    cov = covariance[:2, :2]
    moved = math.hypot(prior.x_m, prior.y_m)
    if moved < 0.01:
        return float(math.sqrt(max(float(np.linalg.eigvalsh(cov).max()), 0.0)))
    u = np.array([prior.x_m, prior.y_m]) / moved
    return float(math.sqrt(max(float(u @ cov @ u), 0.0)))
