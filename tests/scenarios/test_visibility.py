"""The mapping reference: ray casts of the true scene, chunked past PyBullet's batch limit."""

from __future__ import annotations

import numpy as np
import pybullet as p

from hexapod.scenarios.visibility import (
    MAX_RAYS_PER_BATCH,
    CameraShot,
    cast_rays,
    pixel_rays,
    seen_obstacle_cells,
)
from hexapod.sim.scenes import Scene, block
from hexapod.sim.world import SimWorld
from robot_core.mapping import OCCUPANCY_GRID
from robot_core.perception import CameraConfig
from robot_core.perception.frames import RigidTransform


def test_one_full_batch_more_loses_a_ray() -> None:
    """The control for the chunking: PyBullet answers a batch one ray larger than ours short."""
    cid = p.connect(p.DIRECT)
    try:
        n = MAX_RAYS_PER_BATCH + 1
        assert len(p.rayTestBatch([[0, 0, 1]] * n, [[0, 0, -1]] * n, physicsClientId=cid)) < n
        full = p.rayTestBatch([[0, 0, 1]] * (n - 1), [[0, 0, -1]] * (n - 1), physicsClientId=cid)
        assert len(full) == n - 1
    finally:
        p.disconnect(cid)


def test_rays_beyond_one_batch_all_come_back() -> None:
    cid = p.connect(p.DIRECT)
    try:
        SimWorld(cid, Scene("floor"), floor_friction=1.0).build()
        n = 2 * MAX_RAYS_PER_BATCH + 500
        origins = np.column_stack([np.linspace(-1, 1, n), np.zeros(n), np.ones(n)])
        ends = origins - np.array([0.0, 0.0, 2.0])
        fraction, hit = cast_rays(cid, origins, ends)
        assert fraction.shape == (n,)
        assert np.allclose(fraction, 0.5, atol=1e-3)  # every ray, the last ones too, hit z = 0
        assert np.allclose(hit[:, 2], 0.0, atol=1e-3)
    finally:
        p.disconnect(cid)


def test_a_box_ahead_shows_its_front_not_its_back() -> None:
    camera = CameraConfig()
    box = block("box", 1.5, 0.0, (0.3, 0.3, 0.3))
    # A level camera 0.14 m up at the origin, looking along +x (the body frame with the mount).
    T_world_body = RigidTransform.from_xyz_rpy((0.0, 0.0, 0.09), (0.0, 0.0, 0.0))
    shot = CameraShot(0.0, T_world_body @ camera.T_body_camera())
    seen, rays = seen_obstacle_cells(
        [((box,), [shot])], camera, OCCUPANCY_GRID, (0.04, 0.40), decimation=4
    )
    assert rays == pixel_rays(camera, 4).shape[0]
    xy = OCCUPANCY_GRID.cell_to_world(np.argwhere(seen))
    assert xy.size > 0
    assert xy[:, 0].min() >= 1.3 and xy[:, 0].max() <= 1.40  # the near face's cells only
    # Control: nothing is seen when the box is not in the world.
    none, _ = seen_obstacle_cells([((), [shot])], camera, OCCUPANCY_GRID, (0.04, 0.40), 4)
    assert not none.any()
