"""One depth frame → updated occupancy map: the pure core robot-core's loop calls at camera rate.

depth (optical frame) → points (Eq. 2.2, optionally decimated) → body (``T_body_camera``) →
level frame (IMU roll/pitch, odometry yaw, body height) → floor fit (RANSAC or RANSOP, gated
against the mount/IMU prior ``z = 0``; last good plane kept) → world (odometry x, y) → height
band → occupancy update with ray clearing. The planning map is derived on demand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.mapping.occupancy import IntegrationStats, MappingConfig, OccupancyMap
from robot_core.mapping.planning_map import planning_map
from robot_core.perception.camera_model import CameraConfig
from robot_core.perception.cloud import depth_to_points
from robot_core.perception.floor import FloorConfig, FloorTracker, fit_floor
from robot_core.perception.frames import BodyPose
from robot_core.perception.plane import NoFloor, Plane, PlaneFit

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class PerceptionConfig:
    """Camera, floor fit and map, plus the point-cloud decimation (thesis: 5)."""

    camera: CameraConfig = field(default_factory=CameraConfig)
    floor: FloorConfig = field(default_factory=FloorConfig)
    mapping: MappingConfig = field(default_factory=MappingConfig)
    decimation: int = 1

    def __post_init__(self) -> None:
        if self.decimation < 1:
            raise ConfigError("perception.decimation must be >= 1")


@dataclass(frozen=True, eq=False)
class FrameReport:
    """What one frame found: the fit result, the floor used (world frame) and the map update."""

    floor: PlaneFit | NoFloor
    floor_world: Plane
    stats: IntegrationStats
    skipped: str = ""
    """Non-empty when the frame was not integrated (e.g. a non-finite pose)."""

    @property
    def floor_found(self) -> bool:
        return isinstance(self.floor, PlaneFit)


@dataclass(frozen=True, eq=False)
class LevelFrame:
    """One frame's points (N, 3) and camera centre (3,) in the level frame, and its floor."""

    points: FloatArray
    origin: FloatArray
    fit: PlaneFit | NoFloor
    plane_level: Plane

    def obstacle_xy(self, band: MappingConfig) -> FloatArray:
        """Level-frame xy (K, 2) of the points in the map's obstacle height band."""
        with np.errstate(invalid="ignore"):
            h = self.plane_level.signed_distance(self.points)
        hit = (h >= band.min_obstacle_height_m) & (h <= band.max_obstacle_height_m)
        return np.asarray(self.points[hit, :2])

    def rotated(self, yaw_rad: float) -> LevelFrame:
        """The same frame turned by ``yaw_rad`` about the level frame's z axis."""
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return LevelFrame(
            self.points @ R.T,
            R @ self.origin,
            self.fit,
            self.plane_level.transformed(R, np.zeros(3)),
        )


_EMPTY_STATS = IntegrationStats(0, 0, 0, 0, 0)


class DepthMapper:
    """Holds the occupancy map and the floor tracker; :meth:`process` one frame at a time."""

    def __init__(self, cfg: PerceptionConfig | None = None, seed: int = 0) -> None:
        self.cfg = cfg if cfg is not None else PerceptionConfig()
        self.map = OccupancyMap(self.cfg.mapping)
        self.floor = FloorTracker(Plane.horizontal(0.0))
        self.rng = np.random.default_rng(seed)
        self._T_body_camera = self.cfg.camera.T_body_camera()
        self._intrinsics = self.cfg.camera.intrinsics

    def reset(self) -> None:
        self.map.reset()
        self.floor.reset()

    def points_level(self, depth_m: npt.ArrayLike, pose: BodyPose) -> tuple[FloatArray, FloatArray]:
        """Points (N, 3) and the camera centre (3,) in the level frame."""
        pts_cam = depth_to_points(
            depth_m, self._intrinsics, self.cfg.decimation, self.cfg.camera.max_range_m
        )
        T_level_camera = pose.T_level_body() @ self._T_body_camera
        return T_level_camera.apply(pts_cam), T_level_camera.t

    def process(self, depth_m: npt.ArrayLike, pose: BodyPose) -> FrameReport:
        """Integrate one depth frame (H, W) in metres taken at ``pose``. Never raises on
        NaN/inf/zero pixels; raises ``ValueError`` for an image of the wrong shape."""
        pose_values = (pose.x_m, pose.y_m, pose.yaw_rad, pose.z_m, pose.roll_rad, pose.pitch_rad)
        if not all(math.isfinite(v) for v in pose_values):
            depth_to_points(depth_m, self._intrinsics, self.cfg.decimation)  # shape check
            return FrameReport(
                NoFloor("non-finite pose"),
                self._floor_world(self._current(), pose),
                _EMPTY_STATS,
                skipped="non-finite pose",
            )
        return self.integrate_level(self.level_frame(depth_m, pose), pose)

    def level_frame(self, depth_m: npt.ArrayLike, pose: BodyPose) -> LevelFrame:
        """The first half of :meth:`process`: the frame's points in the level frame and its
        floor (a localiser matches these before they go into the map)."""
        pts, origin = self.points_level(depth_m, pose)
        result = fit_floor(pts, self.floor.prior, self.cfg.floor, self.rng)
        return LevelFrame(pts, origin, result, self.floor.update(result))

    def integrate_level(self, frame: LevelFrame, pose: BodyPose) -> FrameReport:
        """The second half: integrate the level-frame points at ``pose``'s x, y."""
        shift = np.array([pose.x_m, pose.y_m, 0.0])
        plane_world = self._floor_world(frame.plane_level, pose)
        stats = self.map.integrate(frame.points + shift, frame.origin + shift, plane_world)
        return FrameReport(frame.fit, plane_world, stats)

    def planning_map(self) -> npt.NDArray[np.uint8]:
        """The 200 × 200 uint8 planning map (``PlanCell`` codes, ``plan[ix, iy]``)."""
        return planning_map(self.map)

    def _current(self) -> Plane:
        return self.floor.last_good if self.floor.last_good is not None else self.floor.prior

    @staticmethod
    def _floor_world(plane_level: Plane, pose: BodyPose) -> Plane:
        return plane_level.transformed(np.eye(3), np.array([pose.x_m, pose.y_m, 0.0]))
