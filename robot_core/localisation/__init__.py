"""Localisation against the map (issue 14): scan matching fused with odometry and the gyro.

:mod:`~robot_core.localisation.matcher` matches one frame's obstacle points to the occupancy
map (a correlative search with a covariance), :mod:`~robot_core.localisation.fusion` fuses
the match with odometry (a Kalman filter on ``T_map_odom``), and
:mod:`~robot_core.localisation.localiser` runs both on each depth frame before the frame is
integrated into the map on the corrected pose (in the perception worker), and
:mod:`~robot_core.localisation.scan_odometry` tracks the body from frame to keyframe for the
stuck cue (:mod:`~robot_core.localisation.stuck`).
"""

from robot_core.localisation.fusion import FusionConfig, PoseFilter, Update, compose, inverse
from robot_core.localisation.localiser import (
    LocalisationConfig,
    LocalisationReport,
    LocalisationStatus,
    LocalisingMapper,
    off_report,
)
from robot_core.localisation.matcher import (
    LikelihoodField,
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
from robot_core.localisation.scan_odometry import ScanOdometry, ScanOdometryConfig, TrackStep
from robot_core.localisation.stuck import (
    Bump,
    BumpCause,
    StuckConfig,
    StuckDetector,
    obstacle_ahead_xy,
)

__all__ = [
    "Bump",
    "BumpCause",
    "FusionConfig",
    "LikelihoodField",
    "LocalisationConfig",
    "LocalisationReport",
    "LocalisationStatus",
    "LocalisingMapper",
    "MatchResult",
    "MatcherConfig",
    "NoMatch",
    "NoMatchReason",
    "PoseFilter",
    "ScanOdometry",
    "ScanOdometryConfig",
    "StuckConfig",
    "StuckDetector",
    "TrackStep",
    "Update",
    "compose",
    "inverse",
    "likelihood_field",
    "mapped_points",
    "match_scan",
    "obstacle_ahead_xy",
    "off_report",
    "scan_radius_m",
    "thin_points",
]
