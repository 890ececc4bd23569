"""What the camera could have seen: the true scene ray-cast from the true camera poses of a run.

The mapping scenario's reference for its IoU. Each depth frame of the run is replayed as a
fan of rays (the camera's own pixel rays, every ``decimation``-th row and column) from the
camera's *true* pose (the simulator's body pose times the mount) into a fresh PyBullet world of
the true boxes — the scene as it stood when the frame was taken (a box removed during the run
is absent from the frames after its removal). A ray's first hit counts when it is a return the
camera gives (depth between its minimum and maximum range) and lies in the mapping's height
band; the cells of those hits, on the occupancy grid, are what the camera could have seen of
the obstacles. The robot's map, poses and floor fit play no part.

PyBullet's ``rayTestBatch`` caps a call at its ``MAX_RAY_INTERSECTION_BATCH_SIZE``: measured
with pybullet 3.2, a batch of 16,384 rays silently returns 16,383 results and a larger one
raises, so the rays go in chunks of ``MAX_RAYS_PER_BATCH`` (16,383), and a short answer is an
error, never a silent gap.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet as p

from hexapod.sim.scenes import Box, Scene
from hexapod.sim.world import SimWorld
from robot_core.mapping import GridSpec
from robot_core.perception import CameraConfig, depth_to_points
from robot_core.perception.frames import RigidTransform

FloatArray = npt.NDArray[np.float64]

MAX_RAYS_PER_BATCH = 16_383
"""The largest ``rayTestBatch`` that answers every ray (16,384 loses the last one)."""


@dataclass(frozen=True)
class CameraShot:
    """One depth frame of a run: its sim time and the camera's true pose."""

    stamp_s: float
    T_world_camera: RigidTransform


def pixel_rays(camera: CameraConfig, decimation: int) -> FloatArray:
    """Ray directions (N, 3) in the optical frame, scaled to unit depth (z = 1), of every
    ``decimation``-th pixel: the projection robot-core's point cloud uses."""
    ones = np.ones((camera.height_px, camera.width_px), dtype=np.float32)
    return depth_to_points(ones, camera.intrinsics, decimation)


def cast_rays(
    client_id: int, origins: FloatArray, ends: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """First hits of the rays ``origins[i] → ends[i]`` (world frame): (hit fraction (N,), hit
    position (N, 3)); fraction 1 and NaN where nothing was hit. Chunked to the batch limit."""
    n = origins.shape[0]
    fraction = np.ones(n)
    position = np.full((n, 3), np.nan)
    for lo in range(0, n, MAX_RAYS_PER_BATCH):
        hi = min(n, lo + MAX_RAYS_PER_BATCH)
        results = p.rayTestBatch(
            origins[lo:hi].tolist(),
            ends[lo:hi].tolist(),
            numThreads=0,
            physicsClientId=client_id,
        )
        if len(results) != hi - lo:
            raise RuntimeError(f"rayTestBatch returned {len(results)} results for {hi - lo} rays")
        for k, (uid, _link, frac, pos, _normal) in enumerate(results):
            if uid >= 0:
                fraction[lo + k] = frac
                position[lo + k] = pos
    return fraction, position


def seen_obstacle_cells(
    epochs: Sequence[tuple[tuple[Box, ...], Sequence[CameraShot]]],
    camera: CameraConfig,
    grid: GridSpec,
    band_m: tuple[float, float],
    decimation: int,
) -> tuple[npt.NDArray[np.bool_], int]:
    """Cells (``[ix, iy]``) of ``grid`` holding a true obstacle return that one of the shots
    could have given, and the number of rays cast. ``epochs``: the boxes standing and the shots
    taken while they stood."""
    rays = pixel_rays(camera, decimation)
    n = grid.size_cells
    seen = np.zeros(n * n, dtype=bool)
    cast = 0
    for boxes, shots in epochs:
        if not shots:
            continue
        cid = p.connect(p.DIRECT)
        try:
            SimWorld(cid, Scene("visibility", boxes=boxes), floor_friction=1.0).build()
            for shot in shots:
                T = shot.T_world_camera
                ends = T.apply(rays * camera.max_range_m)
                origins = np.broadcast_to(T.t, ends.shape).copy()
                fraction, hit = cast_rays(cid, origins, ends)
                cast += ends.shape[0]
                depth = fraction * camera.max_range_m
                ok = (fraction < 1.0) & (depth >= camera.min_range_m)
                ok &= (hit[:, 2] >= band_m[0]) & (hit[:, 2] <= band_m[1])
                cells, inside = grid.world_to_cell(hit[ok, :2])
                seen[grid.flat_index(cells[inside])] = True
        finally:
            p.disconnect(cid)
    return seen.reshape(n, n), cast
