"""Perception: depth camera model, depth → point cloud (Eq. 2.2), floor fit (RANSAC, RANSOP).

Pure functions of their inputs: no time, threads, bus or PyBullet. Frames and the camera
convention are in ``docs/perception.md``.
"""

from robot_core.perception.camera_model import (
    R_LINK_OPTICAL,
    CameraConfig,
    CameraIntrinsics,
    DepthImage,
)
from robot_core.perception.cloud import depth_to_points
from robot_core.perception.floor import FloorConfig, FloorTracker, fit_floor
from robot_core.perception.frames import BodyPose, RigidTransform, quaternion_to_rpy
from robot_core.perception.plane import FloorResult, NoFloor, Plane, PlaneFit, fit_plane_lsq
from robot_core.perception.ransac import RansacConfig, fit_floor_ransac
from robot_core.perception.ransop import RansopConfig, fit_floor_ransop, sample_success_probability

__all__ = [
    "R_LINK_OPTICAL",
    "BodyPose",
    "CameraConfig",
    "CameraIntrinsics",
    "DepthImage",
    "FloorConfig",
    "FloorResult",
    "FloorTracker",
    "NoFloor",
    "Plane",
    "PlaneFit",
    "RansacConfig",
    "RansopConfig",
    "RigidTransform",
    "depth_to_points",
    "fit_floor",
    "fit_floor_ransac",
    "fit_floor_ransop",
    "fit_plane_lsq",
    "quaternion_to_rpy",
    "sample_success_probability",
]
