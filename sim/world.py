"""A :class:`~sim.scenes.Scene` built in a PyBullet client: the floor, named boxes, a platform.

Boxes can be added and removed by name at any time, also while the robot runs. The world keeps
its boxes as data (their spawn poses), so :meth:`SimWorld.build` re-creates the same world after
``resetSimulation``: a box added at runtime stays part of the world until it is removed, and a
dynamic box comes back at its spawn pose on a reset. The scene's platform (if any) is driven by
:meth:`SimWorld.drive` before every physics substep, in lockstep with the simulation.
"""

from __future__ import annotations

import dataclasses
import logging
import math

import pybullet as p

from hexapod.sim.platforms import PlatformBody
from hexapod.sim.scenes import Box, Scene

log = logging.getLogger(__name__)

FLOOR_NAME = "floor"
_FLOOR_VISUAL_HALF_M = (25.0, 25.0, 0.001)
_FLOOR_COLOR = (0.75, 0.75, 0.72, 1.0)


class SimWorld:
    """The floor and the boxes of one scene in the PyBullet client ``client_id``."""

    def __init__(self, client_id: int, scene: Scene, floor_friction: float) -> None:
        self.client_id = client_id
        self._scene = scene
        self.floor_friction = (
            scene.floor_friction if scene.floor_friction is not None else floor_friction
        )
        self.floor_id = -1
        self._boxes: dict[str, Box] = {box.name: box for box in scene.boxes}
        self._body_ids: dict[str, int] = {}
        self.platform: PlatformBody | None = None
        """The scene's platform as built (``None`` without one); rebuilt by :meth:`build`."""

    @property
    def scene(self) -> Scene:
        """The scene as it is now: the original one with its boxes added and removed since."""
        return dataclasses.replace(self._scene, boxes=tuple(self._boxes.values()))

    # -- building ---------------------------------------------------------------------------

    def build(self) -> None:
        """Create the floor and every box in the client (call after ``resetSimulation``)."""
        self._body_ids.clear()
        self.platform = None
        cid = self.client_id
        collision = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        visual = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=_FLOOR_VISUAL_HALF_M,
            rgbaColor=_FLOOR_COLOR,
            visualFramePosition=(0.0, 0.0, -_FLOOR_VISUAL_HALF_M[2]),
            physicsClientId=cid,
        )
        self.floor_id = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            physicsClientId=cid,
        )
        p.changeDynamics(
            self.floor_id, -1, lateralFriction=self.floor_friction, physicsClientId=cid
        )
        for box in self._boxes.values():
            self._body_ids[box.name] = self._create(box)
        if self._scene.platform is not None:
            self.platform = PlatformBody(cid, self._scene.platform, self.floor_friction)

    @property
    def start_height_m(self) -> float:
        """Height (m) of the surface the robot starts on (0 = the floor)."""
        return self._scene.start_height_m

    def drive(self, t_s: float) -> None:
        """Move the platform (if any) to its schedule at sim time ``t_s`` (s since the reset)."""
        if self.platform is not None:
            self.platform.drive(t_s)

    def shiny_body_ids(self) -> frozenset[int]:
        """PyBullet ids of the bodies the depth camera gets no return from (valid until reset)."""
        ids = {self._body_ids[name] for name, box in self._boxes.items() if box.shiny}
        if self._scene.shiny_floor:
            ids.add(self.floor_id)
        return frozenset(ids)

    def _create(self, box: Box) -> int:
        cid = self.client_id
        half = tuple(s / 2.0 for s in box.size_m)
        collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        visual = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=box.color, physicsClientId=cid
        )
        body = p.createMultiBody(
            baseMass=box.mass_kg,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            basePosition=box.center_m,
            baseOrientation=(0.0, 0.0, math.sin(box.yaw_rad / 2), math.cos(box.yaw_rad / 2)),
            physicsClientId=cid,
        )
        p.changeDynamics(body, -1, lateralFriction=self.floor_friction, physicsClientId=cid)
        return int(body)

    # -- runtime changes ----------------------------------------------------------------------

    def add_box(self, box: Box) -> int:
        """Add ``box`` now; returns its PyBullet body id. Names are unique."""
        platform = self._scene.platform
        if (
            box.name in self._boxes
            or box.name == FLOOR_NAME
            or (platform is not None and box.name == platform.name)
        ):
            raise ValueError(f"a box named {box.name!r} is already in the world")
        self._boxes[box.name] = box
        self._body_ids[box.name] = self._create(box)
        log.debug("added box %s at %s", box.name, box.center_m)
        return self._body_ids[box.name]

    def remove_box(self, name: str) -> None:
        """Remove the box called ``name`` now."""
        if name not in self._boxes:
            raise KeyError(f"no box named {name!r}; boxes: {', '.join(self.box_names())}")
        del self._boxes[name]
        body = self._body_ids.pop(name, None)
        if body is not None:
            p.removeBody(body, physicsClientId=self.client_id)
        log.debug("removed box %s", name)

    # -- queries ------------------------------------------------------------------------------

    def box_names(self) -> tuple[str, ...]:
        """Names of the boxes currently in the world, in insertion order."""
        return tuple(self._boxes)

    def box(self, name: str) -> Box:
        """The box called ``name`` as it was spawned."""
        return self._boxes[name]

    def body_id(self, name: str) -> int:
        """PyBullet body id of the box (or ``"floor"``) called ``name``."""
        if name == FLOOR_NAME:
            return self.floor_id
        return self._body_ids[name]

    def name_of(self, body_id: int) -> str | None:
        """Name of the floor or box with PyBullet id ``body_id``; ``None`` for other bodies."""
        if body_id == self.floor_id:
            return FLOOR_NAME
        if self.platform is not None and body_id == self.platform.body_id:
            return self.platform.platform.name
        for name, body in self._body_ids.items():
            if body == body_id:
                return name
        return None

    def box_pose(self, name: str) -> tuple[tuple[float, float, float], float]:
        """Current centre (m, world) and yaw (rad) of box ``name`` (dynamic boxes move)."""
        pos, quat = p.getBasePositionAndOrientation(
            self._body_ids[name], physicsClientId=self.client_id
        )
        yaw = p.getEulerFromQuaternion(quat)[2]
        return (float(pos[0]), float(pos[1]), float(pos[2])), float(yaw)
