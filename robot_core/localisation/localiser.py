"""Depth frame + odometry → corrected map pose, and the map built on it.

:class:`LocalisingMapper` wraps the pure :class:`~robot_core.mapping.DepthMapper`: each frame's
points are put in the level frame at the predicted map pose (odometry carried by the last
correction), its obstacle points are matched to the map built so far
(:mod:`robot_core.localisation.matcher`), the match is fused with the prediction
(:mod:`robot_core.localisation.fusion`), and only then is the frame integrated — on the
corrected pose. A frame with too little structure (open floor, the first frames of an empty
map) leaves the pose on odometry and says so in its :class:`LocalisationReport`.

It runs where the depth mapper runs (the perception worker), never in the 40 Hz tick.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
import numpy.typing as npt

from robot_core.localisation.fusion import FusionConfig, PoseFilter, Update, compose
from robot_core.localisation.matcher import (
    HitCentroids,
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
from robot_core.localisation.near_field import blocked_share, expected_floor_mask
from robot_core.localisation.scan_odometry import ScanOdometry, ScanOdometryConfig
from robot_core.localisation.stuck import StuckConfig
from robot_core.mapping import DepthMapper, FrameReport
from robot_core.odometry import Pose2
from robot_core.perception import BodyPose

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LocalisationConfig:
    """Issue 14's machinery: ``enabled`` gates all of it (off: the robot as before — map and
    pose on odometry, no bump detection); ``matching`` gates the scan matching.

    Matching is on by default since 2026-12-25: with the scan matched only where the map
    observed something and the fusion's heading noise the gyro's, it ends ``explore`` within
    5 cm of the truth on seeds 0, 2, 4 and 6 (odometry alone: 0.04-0.23 m) and
    ``planning-random``'s 25 goals in the room within 4 cm (docs/localisation.md,
    "Measured"). Off, the pose and the map are odometry's; the blocked-view and bump cues do
    not need it."""

    enabled: bool = True
    matching: bool = True
    matcher: MatcherConfig = field(default_factory=MatcherConfig)
    fusion: FusionConfig = field(default_factory=FusionConfig)
    stuck: StuckConfig = field(default_factory=StuckConfig)
    """Bump detection in the tick (needs matched frames: off with localisation off)."""
    scan_odometry: ScanOdometryConfig = field(default_factory=ScanOdometryConfig)
    """The frame-to-keyframe track the stuck cue compares odometry with."""


class LocalisationStatus(Enum):
    """The pose source of the newest frame, for the state and the console."""

    OFF = "localisation off: odometry only"
    UNMATCHED = "scan matching not fused (off): odometry only"
    MATCHED = "matched to the map"
    NO_STRUCTURE = "too little structure in view: odometry only"
    NO_MAP = "too little map yet: odometry only"
    NEW_VIEW = "view mostly unmapped yet: odometry only"
    POOR_FIT = "scan does not fit the map: odometry only"
    REFUSED = "match refused (too far from odometry): odometry only"


@dataclass(frozen=True)
class LocalisationReport:
    """What localisation did with one frame; ``correction`` is ``T_map_odom`` after it."""

    status: LocalisationStatus
    correction: Pose2
    sigma_xy_m: float
    sigma_yaw_rad: float
    confidence: float
    confident: bool
    points: int
    inlier_ratio: float = 0.0
    frame_odom: Pose2 | None = None
    """The odometry pose this frame was taken at."""
    match_pose: Pose2 | None = None
    """The frame's raw scan match to the map (map frame), before fusion (None: not matched,
    or ``matching`` off)."""
    track_pose: Pose2 | None = None
    """The frame's pose on the scan-odometry track (its own frame, which starts at
    odometry's; :mod:`robot_core.localisation.scan_odometry`): placed by the frame's match to
    the keyframe when there was one, else carried on by odometry. The stuck cue compares
    how far it moved with how far odometry did (None: bump detection off)."""
    track_matched: bool = False
    """The frame's match to the keyframe pins the body along odometry's motion
    (``TrackStep.informative``): only such frames count for the stuck cue."""
    view_blocked_share: float = 0.0
    """Share of the floor the camera always sees ahead that returned no depth in this frame
    (:mod:`robot_core.localisation.near_field`): near 1 with a box in the blind zone."""
    match_s: float = 0.0
    """Wall time of the localisation step for this frame: thinning the scan, the likelihood
    fields, the searches (map and keyframe) and the fusion (not the point cloud and floor fit
    the map needs anyway)."""
    match_cpu_s: float = 0.0
    """The same step's CPU time (``time.process_time``: every thread of the process, so
    OpenCV's helpers count, and so does any other thread's work meanwhile — an upper bound):
    what it costs on a machine shared with other work, where wall time also counts the waits
    for a core."""

    def map_pose(self, odom: Pose2) -> Pose2:
        """The map pose of an odometry pose (this frame's correction applied to it)."""
        return compose(self.correction, odom)


def off_report() -> LocalisationReport:
    return LocalisationReport(LocalisationStatus.OFF, Pose2(), 0.0, 0.0, 0.0, False, 0)


_NO_MATCH_STATUS = {
    NoMatchReason.FEW_POINTS: LocalisationStatus.NO_STRUCTURE,
    NoMatchReason.FEW_MAP_CELLS: LocalisationStatus.NO_MAP,
    NoMatchReason.POOR_FIT: LocalisationStatus.POOR_FIT,
    NoMatchReason.NEW_VIEW: LocalisationStatus.NEW_VIEW,
}


class LocalisingMapper:
    """A :class:`DepthMapper` whose frames are placed on the matched pose."""

    def __init__(self, mapper: DepthMapper, cfg: LocalisationConfig | None = None) -> None:
        self.mapper = mapper
        self.cfg = cfg if cfg is not None else LocalisationConfig()
        self.filter = PoseFilter(self.cfg.fusion)
        self.track = ScanOdometry(self.cfg.matcher, self.cfg.scan_odometry)
        self.last: LocalisationReport = off_report()
        self._floor_mask: npt.NDArray[np.bool_] | None = None
        n = mapper.map.grid.size_cells
        self._hit_sum = np.zeros((n * n, 2))
        self._hit_count = np.zeros(n * n)
        """Sum and count of the obstacle hits that fell in each map cell (on the corrected
        pose): their centroid places a wall within its cell for the matcher."""

    def reset(self) -> None:
        self.mapper.reset()
        self.filter.reset()
        self.track.reset()
        self.last = off_report()
        self._hit_sum[:] = 0.0
        self._hit_count[:] = 0.0

    def centroids(self) -> HitCentroids:
        """Where each map cell's hits lie on average (for the matcher)."""
        return HitCentroids(self.mapper.map.grid.size_cells, self._hit_sum, self._hit_count)

    def _add_hits(self, hits_world_xy: FloatArray) -> None:
        grid = self.mapper.map.grid
        cells, inside = grid.world_to_cell(hits_world_xy)
        flat = grid.flat_index(cells[inside])
        pts = hits_world_xy[inside]
        size = self._hit_count.size
        self._hit_count += np.bincount(flat, minlength=size)
        self._hit_sum[:, 0] += np.bincount(flat, weights=pts[:, 0], minlength=size)
        self._hit_sum[:, 1] += np.bincount(flat, weights=pts[:, 1], minlength=size)

    def mark_obstacles(self, points_xy_m: npt.ArrayLike) -> None:
        """Put obstacle hits at map points the camera cannot see (a bump in its blind zone);
        no ray is traced, so nothing is cleared; a later ray that sees floor there clears
        them as it would any hit."""
        pts = np.asarray(points_xy_m, dtype=np.float64).reshape(-1, 2)
        if pts.shape[0]:
            empty = np.zeros((0, 2))
            self.mapper.map.integrate_xy(pts, empty, pts.mean(axis=0), empty)

    def process(self, depth_m: npt.ArrayLike, odom: BodyPose) -> FrameReport:
        """Integrate one frame taken at the odometry pose ``odom`` (its x, y, yaw; roll,
        pitch and height as measured) on the corrected pose; :attr:`last` says how."""
        if not self.cfg.enabled:
            self.last = off_report()
            return self.mapper.process(depth_m, odom)
        odom2 = Pose2(odom.x_m, odom.y_m, odom.yaw_rad)
        if not all(math.isfinite(v) for v in (odom.x_m, odom.y_m, odom.yaw_rad)):
            return self.mapper.process(depth_m, odom)  # the mapper refuses and says why
        pred = self.filter.predict(odom2)
        pose = BodyPose(pred.x_m, pred.y_m, pred.yaw_rad, odom.z_m, odom.roll_rad, odom.pitch_rad)
        level = self.mapper.level_frame(depth_m, pose)
        if self._floor_mask is None:
            self._floor_mask = expected_floor_mask(self.mapper.cfg.camera, odom.z_m)
        blocked = blocked_share(depth_m, self._floor_mask)
        started = time.perf_counter()
        started_cpu = time.process_time()
        cfg = self.cfg.matcher
        grid = self.mapper.map.grid
        obstacles = level.obstacle_xy(self.mapper.cfg.mapping)
        origin = np.array([pred.x_m, pred.y_m])
        # The track matches points to points; it keeps each cell's first point, as it was
        # measured with (thin_points says why the map match takes the mean). Both keep one
        # point per cell, so either one's count is the frame's scan points.
        track_world = thin_points(obstacles + origin, grid, cfg.max_points, keep="first")
        track_body = _to_body(track_world - origin, pred.yaw_rad)
        # The map match only when it is fused: unfused, a held robot's map walks with its
        # odometry and the match follows (the stuck cue uses the keyframe track instead).
        match: MatchResult | NoMatch | None = None
        if self.cfg.matching:
            scan_world = thin_points(obstacles + origin, grid, cfg.max_points)
            match = self._match_map(_to_body(scan_world - origin, pred.yaw_rad), pred)
        outcome = self.filter.update(odom2, match) if match is not None else Update.PREDICTED
        track = self.track.update(track_body, odom2) if self.cfg.stuck.enabled else None
        fused = self.filter.map_pose(odom2)
        match_s = time.perf_counter() - started
        match_cpu_s = time.process_time() - started_cpu
        turn = math.remainder(fused.yaw_rad - pred.yaw_rad, 2 * math.pi)
        placed = level.rotated(turn) if turn != 0.0 else level
        self._add_hits(
            placed.obstacle_xy(self.mapper.cfg.mapping) + np.array([fused.x_m, fused.y_m])
        )
        report = self.mapper.integrate_level(
            placed,
            BodyPose(fused.x_m, fused.y_m, fused.yaw_rad, odom.z_m, odom.roll_rad, odom.pitch_rad),
        )
        if not self.cfg.matching:
            self.filter.reset()  # nothing fused: the pose is odometry, its σ not the filter's
        self.last = dataclasses.replace(
            self._report(match, outcome, int(track_body.shape[0]), match_s, match_cpu_s),
            view_blocked_share=blocked,
            frame_odom=odom2,
            match_pose=match.pose if isinstance(match, MatchResult) else None,
            track_pose=track.pose if track is not None else None,
            track_matched=track is not None and track.informative,
        )
        return report

    def _match_map(self, scan_body: FloatArray, pred: Pose2) -> MatchResult | NoMatch:
        cfg = self.cfg.matcher
        if scan_body.shape[0] < cfg.min_points:
            return NoMatch(NoMatchReason.FEW_POINTS, int(scan_body.shape[0]))
        if cfg.mapped_points_only:
            observed = self.mapper.map.log_odds != 0.0
            scan_body = mapped_points(scan_body, pred, observed, self.mapper.map.grid)
            if scan_body.shape[0] < cfg.min_points:
                return NoMatch(NoMatchReason.NEW_VIEW, int(scan_body.shape[0]))
        field_ = likelihood_field(
            self.mapper.map.occupied(),
            self.mapper.map.grid,
            cfg,
            (pred.x_m, pred.y_m),
            scan_radius_m(scan_body, cfg),
            self.centroids(),
        )
        return match_scan(field_, scan_body, pred, cfg)

    def _report(
        self,
        match: MatchResult | NoMatch | None,
        outcome: Update,
        points: int,
        match_s: float,
        match_cpu_s: float,
    ) -> LocalisationReport:
        inliers = 0.0
        if match is None:
            status = LocalisationStatus.UNMATCHED
        elif isinstance(match, NoMatch):
            status = _NO_MATCH_STATUS[match.reason]
        else:
            status = (
                LocalisationStatus.MATCHED
                if outcome is Update.MATCHED
                else LocalisationStatus.REFUSED
            )
            inliers = match.inlier_ratio
        f = self.filter
        sigma = f.sigma_xy_m
        return LocalisationReport(
            status=status,
            correction=f.correction,
            sigma_xy_m=sigma,
            sigma_yaw_rad=f.sigma_yaw_rad,
            confidence=f.confidence,
            confident=sigma <= f.cfg.confident_sigma_xy_m,
            points=points,
            inlier_ratio=inliers,
            match_s=match_s,
            match_cpu_s=match_cpu_s,
        )


def _to_body(points_level_xy: FloatArray, yaw_rad: float) -> FloatArray:
    """Level-frame xy → body-frame xy (undo the yaw)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.asarray(points_level_xy @ np.array([[c, -s], [s, c]]))


__all__ = [
    "LocalisationConfig",
    "LocalisationReport",
    "LocalisationStatus",
    "LocalisingMapper",
    "off_report",
]
