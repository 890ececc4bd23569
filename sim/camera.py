"""Simulated ASUS Xtion depth camera: PyBullet's TinyRenderer at the body-front mount.

``DepthCamera(client_id, body_unique_id, config)`` renders metric depth (metres along the
optical axis, (H, W) float32, 0 = no return) from the pose of the body's URDF base link
composed with ``config.T_body_camera()`` (optical frame x right, y down, z forward; see
``docs/perception.md``). Depth outside ``[min_range_m, max_range_m]`` becomes 0. Optional
effects (:class:`DepthEffects`, all off by default, seeded): noise σ = k·z², returns lost at
grazing incidence (the thesis's floor, 5.1), zeros on shiny bodies.

As a sensor plug-in: call :meth:`DepthCamera.poll` with the backend time after each control
step; it renders only when a camera period has elapsed and returns a
:class:`robot_core.hardware.DepthImage` for ``SensorFrame.depth``, else ``None``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet as p

from robot_core.errors import ConfigError
from robot_core.perception.camera_model import CameraConfig, DepthImage
from robot_core.perception.frames import RigidTransform

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class DepthEffects:
    """Real-camera imperfections; the defaults give exact geometry."""

    noise_coeff_per_m: float = 0.0
    """Gaussian depth noise σ = coeff · z² (m); Kinect-class sensors ≈ 0.0014."""
    grazing_dropout_deg: tuple[float, float] = (90.0, 90.0)
    """Incidence angles (from the surface normal) where returns start to vanish and are all
    gone, linearly in between; (90, 90) = off, (70, 82) ≈ the thesis's blind floor."""
    shiny_body_ids: frozenset[int] = frozenset()
    """PyBullet bodies (a scene flag) that return no depth."""
    seed: int = 0

    def __post_init__(self) -> None:
        if self.noise_coeff_per_m < 0:
            raise ConfigError("depth noise_coeff_per_m must be >= 0")
        lo, hi = self.grazing_dropout_deg
        if not 0.0 <= lo <= hi <= 90.0:
            raise ConfigError("grazing_dropout_deg must satisfy 0 <= start <= full <= 90")

    @property
    def grazing_enabled(self) -> bool:
        return self.grazing_dropout_deg[0] < 90.0


def buffer_to_depth(buffer: npt.ArrayLike, near_m: float, far_m: float) -> FloatArray:
    """OpenGL depth buffer values d ∈ [0, 1] → metres along the optical axis."""
    d = np.asarray(buffer, dtype=np.float64)
    return np.asarray(far_m * near_m / (far_m - (far_m - near_m) * d))


def incidence_cosine(depth_m: FloatArray, fx: float, fy: float, cx: float, cy: float) -> FloatArray:
    """|cos| of the angle between each pixel's ray and the surface normal estimated from the
    depth image (central differences); 1 where it cannot be estimated (the border, or a
    degenerate neighbourhood), 0 at a pixel with no depth whose neighbours have some.

    A pixel's point is z·(a, b, 1) with a = (u − cx)/fx, b = (v − cy)/fy, so its ray's
    direction is (a, b, 1)/‖(a, b, 1)‖ whatever its depth; the normal is the cross product of
    the horizontal and vertical differences, written out per component (this runs on every
    frame of the simulated camera)."""
    z = np.asarray(depth_m, dtype=np.float64)
    h, w = z.shape
    cos = np.ones((h, w))
    if h < 3 or w < 3:
        return cos
    a = (np.arange(w, dtype=np.float64) - cx) / fx
    b = (np.arange(h, dtype=np.float64) - cy) / fy
    x, y = z * a[None, :], z * b[:, None]
    # Central differences on the interior (the border has a zero difference: no normal).
    ux, uy, uz = (c[1:-1, 2:] - c[1:-1, :-2] for c in (x, y, z))
    vx, vy, vz = (c[2:, 1:-1] - c[:-2, 1:-1] for c in (x, y, z))
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    ai, bi = a[None, 1:-1], b[1:-1, None]
    dot = (nx * ai + ny * bi + nz) / np.sqrt(ai * ai + bi * bi + 1.0)
    zi = z[1:-1, 1:-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        inner = np.where(zi > 0, np.abs(dot), 0.0) / norm
    cos[1:-1, 1:-1] = np.where(np.isfinite(inner) & (norm > 0), inner, 1.0)
    return cos


class CaptureSchedule:
    """When a camera of period ``period_s`` captures: at the first stamp it is asked about
    (the reset frame), then once every period."""

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self._next_s: float | None = None

    def reset(self) -> None:
        self._next_s = None

    def due(self, stamp_s: float) -> bool:
        """Whether a frame is due at ``stamp_s`` (and if so, the next one is scheduled)."""
        if self._next_s is not None and stamp_s + 1e-9 < self._next_s:
            return False
        if self._next_s is None:
            self._next_s = stamp_s
        while self._next_s <= stamp_s + 1e-9:
            self._next_s += self.period_s
        return True


class DepthCamera:
    """A depth camera fixed to ``body_unique_id``'s base link in PyBullet client ``client_id``."""

    near_m: float = 0.02
    far_m: float = 10.0

    def __init__(
        self,
        client_id: int,
        body_unique_id: int,
        config: CameraConfig | None = None,
        effects: DepthEffects | None = None,
    ) -> None:
        self.client_id = client_id
        self.body_unique_id = body_unique_id
        self.config = config if config is not None else CameraConfig()
        self.effects = effects if effects is not None else DepthEffects()
        self._T_body_camera = self.config.T_body_camera()
        self._rng = np.random.default_rng(self.effects.seed)
        self._schedule = CaptureSchedule(self.config.period_s)
        k = self.config.intrinsics
        self._projection = p.computeProjectionMatrixFOV(
            fov=self.config.vertical_fov_deg,
            aspect=k.width_px / k.height_px,
            nearVal=self.near_m,
            farVal=self.far_m,
            physicsClientId=client_id,
        )

    def reset(self, seed: int | None = None) -> None:
        """Forget the capture schedule; reseed the effects if ``seed`` is given."""
        self._schedule.reset()
        if seed is not None:
            self._rng = np.random.default_rng(seed)

    def T_world_body(self) -> RigidTransform:
        """The base link frame (not the inertial frame PyBullet reports) in the world."""
        cid = self.client_id
        pos, orn = p.getBasePositionAndOrientation(self.body_unique_id, physicsClientId=cid)
        info = p.getDynamicsInfo(self.body_unique_id, -1, physicsClientId=cid)
        inv_pos, inv_orn = p.invertTransform(info[3], info[4])
        link_pos, link_orn = p.multiplyTransforms(pos, orn, inv_pos, inv_orn)
        R = np.asarray(p.getMatrixFromQuaternion(link_orn)).reshape(3, 3)
        return RigidTransform(R, np.asarray(link_pos, dtype=np.float64))

    def T_world_camera(self) -> RigidTransform:
        return self.T_world_body() @ self._T_body_camera

    def render(self) -> npt.NDArray[np.float32]:
        """One depth frame now: (H, W) float32 metres along the optical axis, 0 = no return."""
        cfg, fx = self.config, self.effects
        k = cfg.intrinsics
        T = self.T_world_camera()
        eye = T.t
        view = p.computeViewMatrix(
            cameraEyePosition=eye.tolist(),
            cameraTargetPosition=(eye + T.R[:, 2]).tolist(),
            cameraUpVector=(-T.R[:, 1]).tolist(),
            physicsClientId=self.client_id,
        )
        flags = 0 if fx.shiny_body_ids else p.ER_NO_SEGMENTATION_MASK
        _, _, _, depth_buf, seg = p.getCameraImage(
            k.width_px,
            k.height_px,
            viewMatrix=view,
            projectionMatrix=self._projection,
            renderer=p.ER_TINY_RENDERER,
            flags=flags,
            physicsClientId=self.client_id,
        )
        buf = np.reshape(np.asarray(depth_buf, dtype=np.float64), (k.height_px, k.width_px))
        depth = buffer_to_depth(buf, self.near_m, self.far_m)
        depth[buf >= 1.0] = 0.0  # nothing rendered there
        if fx.shiny_body_ids:
            seg_ids = np.reshape(np.asarray(seg), (k.height_px, k.width_px))
            depth[np.isin(seg_ids, list(fx.shiny_body_ids))] = 0.0
        if fx.grazing_enabled:
            depth = self._grazing_dropout(depth)
        if fx.noise_coeff_per_m > 0:
            depth = depth + self._rng.normal(size=depth.shape) * fx.noise_coeff_per_m * depth**2
        depth = np.where((depth >= cfg.min_range_m) & (depth <= cfg.max_range_m), depth, 0.0)
        return depth.astype(np.float32)

    def poll(self, stamp_s: float) -> DepthImage | None:
        """A frame if one is due at backend time ``stamp_s`` (camera rate), else ``None``."""
        if not self._schedule.due(stamp_s):
            return None
        return DepthImage(stamp_s, self.render())

    def _grazing_dropout(self, depth: FloatArray) -> FloatArray:
        lo, hi = (math.radians(a) for a in self.effects.grazing_dropout_deg)
        k = self.config.intrinsics
        cos = incidence_cosine(depth, k.fx_px, k.fy_px, k.cx_px, k.cy_px)
        angle = np.arccos(np.clip(cos, 0.0, 1.0))
        if hi <= lo:
            keep = (angle < hi).astype(np.float64)
        else:
            keep = np.clip((hi - angle) / (hi - lo), 0.0, 1.0)
        return np.where(self._rng.random(depth.shape) < keep, depth, 0.0)
