"""The depth camera as perception sees it: intrinsics, range, mount pose, frame rate.

Defaults are the ASUS Xtion Pro Live of the thesis (3.5, Table 3.1): 320×240 depth,
45° vertical field of view (square pixels give 57.8° horizontal, the datasheet's 58°),
valid 0.8–3.5 m, zeros outside. The optical frame is x right, y down, z forward (OpenCV);
pixel (i, j) is column i, row j, row 0 at the top (``docs/perception.md``).

The mount is given as the pose of a *camera link* frame in the body frame (x forward, y left,
z up, like the body; positive pitch tilts it down), and the optical frame is that link frame
rotated so z looks along the link's x: ``T_body_camera = T_body_link · R_link_optical``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.perception.frames import RigidTransform

FloatArray = npt.NDArray[np.float64]

#: Columns are the optical axes (x right, y down, z forward) in a link frame (x fwd, y left, z up).
R_LINK_OPTICAL: FloatArray = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of Eq. 2.2 in pixels: focal lengths and principal point."""

    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float

    def __post_init__(self) -> None:
        if self.width_px < 1 or self.height_px < 1:
            raise ConfigError("camera resolution must be at least 1×1")
        if not (self.fx_px > 0 and self.fy_px > 0):
            raise ConfigError("camera focal lengths must be > 0")


@dataclass(frozen=True)
class CameraConfig:
    """A depth camera on the body's front. Angles in degrees where the name says so."""

    width_px: int = 320
    height_px: int = 240
    vertical_fov_deg: float = 45.0
    principal_point_px: tuple[float, float] | None = None
    """(cx, cy); ``None`` means the PyBullet renderer's (W/2, H/2 − 1), measured on this machine."""
    min_range_m: float = 0.8
    max_range_m: float = 3.5
    rate_hz: float = 10.0
    mount_xyz_m: tuple[float, float, float] = (0.13, 0.0, 0.05)
    """Camera link origin in the body frame (on the body's front, above the coxa plane)."""
    mount_rpy_rad: tuple[float, float, float] = (0.0, math.radians(15.0), 0.0)
    """Camera link attitude in the body frame; pitch > 0 looks down."""

    def __post_init__(self) -> None:
        if self.width_px < 1 or self.height_px < 1:
            raise ConfigError("camera resolution must be at least 1×1")
        if not 1.0 < self.vertical_fov_deg < 179.0:
            raise ConfigError("camera.vertical_fov_deg must be in (1, 179)")
        if not 0.0 < self.min_range_m < self.max_range_m:
            raise ConfigError("camera range must satisfy 0 < min_range_m < max_range_m")
        if self.rate_hz <= 0:
            raise ConfigError("camera.rate_hz must be > 0")

    @property
    def intrinsics(self) -> CameraIntrinsics:
        """Square pixels: f = (H/2) / tan(vfov/2)."""
        f = 0.5 * self.height_px / math.tan(math.radians(self.vertical_fov_deg) / 2.0)
        if self.principal_point_px is None:
            cx, cy = self.width_px / 2.0, self.height_px / 2.0 - 1.0
        else:
            cx, cy = self.principal_point_px
        return CameraIntrinsics(self.width_px, self.height_px, f, f, cx, cy)

    @property
    def horizontal_fov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(0.5 * self.width_px / self.intrinsics.fx_px))

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz

    def T_body_camera(self) -> RigidTransform:
        """Optical frame → body frame."""
        link = RigidTransform.from_xyz_rpy(self.mount_xyz_m, self.mount_rpy_rad)
        return RigidTransform(link.R @ R_LINK_OPTICAL, link.t)


@dataclass(frozen=True, eq=False)
class DepthImage:
    """One depth frame: metres along the optical axis, (H, W) float32, 0 = no return.

    A backend with a depth camera puts one in ``SensorFrame.depth`` when a frame is captured
    (at the camera rate); ``stamp_s`` is the capture time in backend time (≤ the frame's stamp).
    """

    stamp_s: float
    depth_m: npt.NDArray[np.float32]
