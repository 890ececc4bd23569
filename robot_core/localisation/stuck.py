"""Stuck and bump detection: the feet walk, the tracked pose does not follow (issue 14).

Odometry integrates what the feet were commanded to do; against a box in the camera's blind
zone the feet keep stepping while the body stays (or slides). Frames matched to earlier
frames (the scan-odometry track, :mod:`robot_core.localisation.scan_odometry`) see the walls
beyond stand still, so the *tracked pose* stops while odometry walks on.
:class:`StuckDetector` keeps the last ``window_s`` of both and reports a bump when, over that
window, the gait was commanded to translate, odometry moved at least ``min_odom_m`` and the
tracked pose moved less than ``follow_ratio`` of it — only while frames are being matched
(without matches there is nothing to compare odometry with, and it does not guess). The bump
carries odometry's motion the track did not make, for robot-core to take back. A horizontal
IMU jolt above ``jolt_m_s2`` (off by default: the walking gait's own accelerations reach it
on the noisy sim IMU) also counts.

The contract's ``SensorFrame`` carries joint positions and velocities but no servo load, so
the servo position-error/load cue of the issue is not used (docs/localisation.md says so).
Pure: samples in, a typed :class:`Bump` or None out; no clock of its own.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from robot_core.errors import ConfigError
from robot_core.odometry import Pose2

MARK_STEP_M = 0.025
"""Spacing of a marked obstacle's points (half an occupancy cell: every cell it covers)."""


@dataclass(frozen=True)
class StuckConfig:
    enabled: bool = True
    window_s: float = 0.8
    """How far back the motions are compared (the stop comes within this plus a frame)."""
    min_odom_m: float = 0.04
    """Odometry must have walked at least this far in the window."""
    follow_ratio: float = 0.3
    """The map pose moved less than this share of odometry's motion: stuck."""
    min_matched_share: float = 0.5
    """Share of the window's samples that must be matched frames."""
    jolt_m_s2: float = math.inf
    """Horizontal acceleration spike that counts as a bump (inf: not used)."""
    blocked_share: float = 0.8
    """A frame whose always-seen floor ahead is blanked by at least this share is a blocked
    view (``near_field``); walking forward into an unexplained blocked view is a bump."""
    refractory_s: float = 2.0
    """After a bump no other is reported for this long (the robot is stopping, backing off)."""
    blocked_ticks: int = 3
    """Ticks in a row the blocked view must last (a dropout of one frame is not a box)."""
    mark_ahead_m: float = 0.3
    """Where the marked obstacle begins, ahead of the body centre (past the front feet)."""
    mark_depth_m: float = 0.5
    """How deep the marked obstacle is along the direction of travel: what is bumped into is
    of unknown size, so the mark fills what the camera cannot see ahead, from the front feet
    to its 0.8 m near limit, where it sees the floor again."""
    mark_width_m: float = 0.4
    """Width of the marked obstacle across the direction of travel: the width of the view
    whose blanking is a blocked view, the central half of the 58° field of view, at the
    0.8 m near limit (2 × 0.8 m × tan 14.5° = 0.41 m). It was 0.3 m, the width of the box
    ``blind-zone`` drops, and going round that box a leg caught its side on 19 of 20 seeds."""

    def __post_init__(self) -> None:
        if self.window_s <= 0 or self.min_odom_m <= 0 or not 0 < self.follow_ratio < 1:
            raise ConfigError("localisation.stuck: need window_s, min_odom_m > 0, 0 < ratio < 1")
        if not 0 <= self.min_matched_share <= 1 or self.jolt_m_s2 <= 0:
            raise ConfigError("localisation.stuck: bad min_matched_share or jolt_m_s2")
        if self.mark_ahead_m < 0 or self.mark_width_m <= 0 or self.mark_depth_m < 0:
            raise ConfigError("localisation.stuck: need mark_ahead_m, mark_depth_m >= 0, width > 0")
        if self.refractory_s < 0:
            raise ConfigError("localisation.stuck.refractory_s must be >= 0")
        if not 0 < self.blocked_share <= 1 or self.blocked_ticks < 1:
            raise ConfigError("localisation.stuck: need 0 < blocked_share <= 1, blocked_ticks >= 1")


class BumpCause(Enum):
    NOT_FOLLOWING = "the feet walked but the walls in view stood still"
    BLIND_ZONE = "the view ahead is blocked by something too near to see"
    JOLT = "an IMU jolt"


@dataclass(frozen=True)
class Bump:
    cause: BumpCause
    odom_moved_m: float
    map_moved_m: float
    heading_rad: float
    """Direction of the commanded motion (where the obstacle is), in the frame of the poses
    the detector was given."""
    slip_xy_m: tuple[float, float] = (0.0, 0.0)
    """Odometry's motion over the window that the tracked pose did not make, in odometry's
    frame: motion that did not happen, for the caller to take back."""

    def describe(self) -> str:
        if self.cause is not BumpCause.NOT_FOLLOWING:
            return f"bumped into something: {self.cause.value}"
        return (
            f"bumped into something: {self.cause.value} "
            f"(odometry {self.odom_moved_m:.2f} m, tracked pose {self.map_moved_m:.2f} m)"
        )


@dataclass(frozen=True)
class _Sample:
    t_s: float
    odom: Pose2
    pose: Pose2
    matched: bool


@dataclass
class StuckDetector:
    cfg: StuckConfig = field(default_factory=StuckConfig)
    _samples: deque[_Sample] = field(default_factory=deque)
    _blocked_ticks: int = 0
    _quiet_until_s: float = -math.inf

    def reset(self) -> None:
        self._samples.clear()
        self._blocked_ticks = 0
        self._quiet_until_s = -math.inf

    def _bump(self, now_s: float, bump: Bump) -> Bump:
        self._samples.clear()
        self._blocked_ticks = 0
        self._quiet_until_s = now_s + self.cfg.refractory_s
        return bump

    def update(
        self,
        now_s: float,
        walking: bool,
        odom: Pose2,
        pose: Pose2,
        matched: bool,
        accel_xy_m_s2: float = 0.0,
        blocked_ahead: bool = False,
    ) -> Bump | None:
        """One tick: ``walking`` when the gait is commanded to translate; ``pose`` the map
        pose, ``matched`` whether the newest frame was matched; ``blocked_ahead`` when the
        view ahead is blocked (share ≥ ``blocked_share``), the gait walks forward and the map
        has nothing there that explains it. Returns a bump once, then starts over (the
        caller stops and backs off)."""
        cfg = self.cfg
        if not cfg.enabled:
            return None
        if not walking or now_s < self._quiet_until_s:
            self._samples.clear()
            self._blocked_ticks = 0
            return None
        self._blocked_ticks = self._blocked_ticks + 1 if blocked_ahead else 0
        if self._blocked_ticks >= cfg.blocked_ticks:
            return self._bump(now_s, Bump(BumpCause.BLIND_ZONE, 0.0, 0.0, pose.yaw_rad))
        if accel_xy_m_s2 > cfg.jolt_m_s2:
            return self._bump(now_s, Bump(BumpCause.JOLT, 0.0, 0.0, pose.yaw_rad))
        self._samples.append(_Sample(now_s, odom, pose, matched))
        while self._samples and now_s - self._samples[0].t_s > cfg.window_s:
            self._samples.popleft()
        first = self._samples[0]
        if now_s - first.t_s < 0.9 * cfg.window_s:
            return None
        odom_moved = math.hypot(odom.x_m - first.odom.x_m, odom.y_m - first.odom.y_m)
        map_moved = math.hypot(pose.x_m - first.pose.x_m, pose.y_m - first.pose.y_m)
        share = sum(s.matched for s in self._samples) / len(self._samples)
        if odom_moved < cfg.min_odom_m or share < cfg.min_matched_share:
            return None
        if map_moved >= cfg.follow_ratio * odom_moved:
            return None
        # The direction the feet pushed, turned into the frame of ``pose``.
        dx, dy = odom.x_m - first.odom.x_m, odom.y_m - first.odom.y_m
        heading = math.atan2(dy, dx) + (pose.yaw_rad - odom.yaw_rad)
        # The tracked motion turned into odometry's frame; what odometry has on top of it
        # did not happen.
        off = odom.yaw_rad - pose.yaw_rad
        px, py = pose.x_m - first.pose.x_m, pose.y_m - first.pose.y_m
        c, s = math.cos(off), math.sin(off)
        slip = (dx - (c * px - s * py), dy - (s * px + c * py))
        bump = Bump(BumpCause.NOT_FOLLOWING, odom_moved, map_moved, heading, slip)
        return self._bump(now_s, bump)


def obstacle_ahead_xy(
    pose: Pose2, heading_rad: float, cfg: StuckConfig
) -> list[tuple[float, float]]:
    """Points (every 2.5 cm) filling the ``mark_width_m`` × ``mark_depth_m`` rectangle that
    begins ``mark_ahead_m`` ahead of ``pose`` along ``heading_rad``, across it (depth 0: one
    short wall)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    across = np.linspace(-cfg.mark_width_m / 2, cfg.mark_width_m / 2,
                         max(2, round(cfg.mark_width_m / MARK_STEP_M) + 1))  # fmt: skip
    rows = max(1, round(cfg.mark_depth_m / MARK_STEP_M) + 1)
    along = cfg.mark_ahead_m + np.linspace(0.0, cfg.mark_depth_m, rows)
    a, b = np.meshgrid(along, across, indexing="ij")
    xs = pose.x_m + c * a - s * b
    ys = pose.y_m + s * a + c * b
    return [(float(x), float(y)) for x, y in zip(xs.ravel(), ys.ravel(), strict=True)]


__all__ = ["Bump", "BumpCause", "StuckConfig", "StuckDetector", "obstacle_ahead_xy"]
