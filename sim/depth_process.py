"""The depth camera rendered in a process of its own, so the control loop never waits for it.

:class:`~sim.depth.DepthSensor` renders in the loop's thread: on one control tick in four the
simulator's step takes ≈ 30 ms of TinyRenderer, which holds the GIL, and a command arriving
then waits for it (docs/bus.md). A real camera delivers frames on its own; this plug-in does
too. A child process holds a mirror of the world — the same scene built by
:class:`~sim.world.SimWorld` and the same robot URDF, in a PyBullet ``DIRECT`` client of its
own — and renders it with the same :class:`~sim.camera.DepthCamera` (same effects, same
seeded noise). At each capture time the plug-in sends the poses of the robot's links (base
pose and joint angles), of every box and of the platform; the frame comes back one or two
ticks later and is delivered with its **capture** stamp (``DepthImage.stamp_s``), which
robot-core uses to place it (:mod:`robot_core.runtime.world_model`). A capture due while the
previous frame is still rendering (the renderer a whole camera period behind, on an overloaded
machine) waits for it, so the camera keeps its rate in simulated time and no frame is lost
(counted in :attr:`ProcessDepthSensor.waits`; skipped only after :data:`RENDER_TIMEOUT_S`).

For real-time runs (``hexapod demo`` / ``hexapod core`` with the sim); the lockstep scenarios
keep the in-thread camera, whose frames are deterministic and on time. One robot per world:
a shared world (:mod:`sim.shared`) keeps the in-thread camera, which sees the other robots.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import multiprocessing
import tempfile
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pybullet as p

from hexapod.sim.camera import CaptureSchedule, DepthCamera, DepthEffects
from hexapod.sim.model import load_robot, robot_urdf
from hexapod.sim.scenes import Box, Scene
from hexapod.sim.sensors import NO_READINGS, Reading, SensorReadings, SimView
from hexapod.sim.world import SimWorld
from robot_core.config import RobotConfig
from robot_core.hardware import SensorFrame
from robot_core.perception import CameraConfig, DepthImage

log = logging.getLogger(__name__)

RENDER_TIMEOUT_S = 2.0
"""How long a capture waits for the previous frame before it is skipped."""

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class BodyState:
    """A body's base pose (its inertial frame, as PyBullet reports it) and joint angles."""

    position: Vec3
    orientation: Quat
    joints_rad: tuple[float, ...]

    @classmethod
    def read(cls, client_id: int, body_id: int) -> BodyState:
        pos, orn = p.getBasePositionAndOrientation(body_id, physicsClientId=client_id)
        n = p.getNumJoints(body_id, physicsClientId=client_id)
        states = p.getJointStates(body_id, range(n), physicsClientId=client_id) if n else ()
        return cls(tuple(pos), tuple(orn), tuple(float(s[0]) for s in states))

    def apply(self, client_id: int, body_id: int) -> None:
        p.resetBasePositionAndOrientation(
            body_id, self.position, self.orientation, physicsClientId=client_id
        )
        for j, q in enumerate(self.joints_rad):
            p.resetJointState(body_id, j, q, physicsClientId=client_id)


@dataclass(frozen=True)
class Rebuild:
    """Build the mirror afresh (after the simulator's reset)."""

    scene: Scene
    effects: DepthEffects
    seed: int


@dataclass(frozen=True)
class Shot:
    """Render one frame of the world in this state."""

    stamp_s: float
    robot: BodyState
    boxes: tuple[tuple[Box, BodyState], ...]
    platform: BodyState | None


class _Mirror:
    """The child's copy of the world (its own PyBullet client)."""

    def __init__(self, config: RobotConfig, camera: CameraConfig) -> None:
        self.config = config
        self.camera_config = camera
        self.client_id = p.connect(p.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="hexapod-render-")
        self.urdf = Path(self._tmp.name) / "hexapod.urdf"
        self.urdf.write_text(robot_urdf(config))
        self.world: SimWorld | None = None
        self.robot_id = -1
        self.camera: DepthCamera | None = None

    def rebuild(self, job: Rebuild) -> None:
        cid = self.client_id
        p.resetSimulation(physicsClientId=cid)
        self.world = SimWorld(cid, job.scene, self.config.sim.floor_friction)
        self.world.build()
        self.robot_id = load_robot(cid, self.urdf).body_id
        self.camera = DepthCamera(cid, self.robot_id, self.camera_config, job.effects)
        self.camera.reset(seed=job.seed)

    def render(self, shot: Shot) -> npt.NDArray[np.float32]:
        world, camera, cid = self.world, self.camera, self.client_id
        if world is None or camera is None:
            raise RuntimeError("render before the first rebuild")
        wanted = {box.name: (box, state) for box, state in shot.boxes}
        for name in set(world.box_names()) - set(wanted):
            world.remove_box(name)
        for name, (box, state) in wanted.items():
            if name not in world.box_names():
                world.add_box(box)
            state.apply(cid, world.body_id(name))
        if shot.platform is not None and world.platform is not None:
            shot.platform.apply(cid, world.platform.body_id)
        shot.robot.apply(cid, self.robot_id)
        camera.effects = dataclasses.replace(camera.effects, shiny_body_ids=world.shiny_body_ids())
        return camera.render()

    def close(self) -> None:
        with contextlib.suppress(p.error):
            p.disconnect(physicsClientId=self.client_id)
        self._tmp.cleanup()


def _serve(conn: Connection, config: RobotConfig, camera: CameraConfig) -> None:
    """The child: rebuild and render on request until told to stop (None) or orphaned."""
    mirror = _Mirror(config, camera)
    try:
        while True:
            try:
                job = conn.recv()
            except (EOFError, OSError):
                return
            if job is None:
                return
            try:
                if isinstance(job, Rebuild):
                    mirror.rebuild(job)
                    continue
                answer: tuple[float, object] = (job.stamp_s, mirror.render(job))
            except Exception as exc:  # a bad job never kills the camera
                log.exception("render process: job failed")
                answer = (getattr(job, "stamp_s", float("nan")), repr(exc))
            try:
                conn.send(answer)
            except OSError:  # the simulator closed the pipe (it stops, or went away)
                return
    finally:
        mirror.close()


class ProcessDepthSensor:
    """The depth camera of :class:`~sim.depth.DepthSensor`, rendered in a child process."""

    def __init__(
        self,
        robot: RobotConfig,
        config: CameraConfig | None = None,
        effects: DepthEffects | None = None,
    ) -> None:
        self.robot = robot
        self.config = config if config is not None else CameraConfig()
        self.effects = effects if effects is not None else DepthEffects()
        self.waits = 0
        """Captures that waited for the previous frame (the renderer a camera period behind)."""
        self.skipped = 0
        """Captures skipped: the previous frame did not come within :data:`RENDER_TIMEOUT_S`."""
        self.failed = 0
        self._conn: Connection | None = None
        self._process: multiprocessing.process.BaseProcess | None = None
        self._schedule = CaptureSchedule(self.config.period_s)
        self._pending = False

    @property
    def provides(self) -> frozenset[Reading]:
        return frozenset({Reading.DEPTH})

    def reset(self, sim: SimView) -> None:
        """Rebuild the mirror from the world as it is now; first capture at the reset frame.
        Draws the camera's seed from the simulator's generator as the in-thread camera does."""
        seed = int(sim.rng.integers(2**63))
        conn = self._connection()
        self._drain(conn, wait_s=1.0 if self._pending else 0.0)
        self._pending = False
        self._schedule.reset()
        conn.send(Rebuild(sim.world.scene, self.effects, seed))

    def read(self, sim: SimView, frame: SensorFrame) -> SensorReadings:
        conn = self._connection()
        image = self._collect(conn, wait_s=0.0)
        if self._schedule.due(frame.stamp_s):
            if self._pending:  # a whole camera period behind: wait, so no frame is lost
                self.waits += 1
                image = self._collect(conn, wait_s=RENDER_TIMEOUT_S)
            if self._pending:
                self.skipped += 1
            else:
                conn.send(self._shot(sim, frame.stamp_s))
                self._pending = True
        return NO_READINGS if image is None else SensorReadings(depth=image)

    def close(self) -> None:
        """Stop the child (it also ends by itself when this process goes away)."""
        conn, process = self._conn, self._process
        self._conn = self._process = None
        if conn is not None:
            with contextlib.suppress(OSError, ValueError):
                conn.send(None)
            conn.close()
        if process is not None:
            process.join(timeout=2.0)
            if process.is_alive():
                process.terminate()
                process.join(timeout=1.0)

    # -- internals --------------------------------------------------------------------------

    def _connection(self) -> Connection:
        if self._conn is None or self._process is None or not self._process.is_alive():
            context = multiprocessing.get_context("spawn")
            parent, child = context.Pipe(duplex=True)
            self._process = context.Process(
                target=_serve, args=(child, self.robot, self.config), name="sim-camera",
                daemon=True,
            )  # fmt: skip
            self._process.start()
            child.close()
            self._conn = parent
            self._pending = False
        return self._conn

    def _collect(self, conn: Connection, wait_s: float) -> DepthImage | None:
        """The frame the child finished, if any, waiting for it up to ``wait_s``."""
        if not self._pending or not conn.poll(wait_s):
            return None
        self._pending = False
        stamp_s, result = conn.recv()
        if isinstance(result, str):
            self.failed += 1
            log.warning("depth frame of %.3f s not rendered: %s", stamp_s, result)
            return None
        return DepthImage(float(stamp_s), result)

    def _drain(self, conn: Connection, wait_s: float) -> None:
        while conn.poll(wait_s):
            conn.recv()
            wait_s = 0.0

    @staticmethod
    def _shot(sim: SimView, stamp_s: float) -> Shot:
        cid, world = sim.client_id, sim.world
        boxes = tuple(
            (world.box(name), BodyState.read(cid, world.body_id(name)))
            for name in world.box_names()
        )
        platform = world.platform
        return Shot(
            stamp_s,
            BodyState.read(cid, sim.robot_id),
            boxes,
            BodyState.read(cid, platform.body_id) if platform is not None else None,
        )


__all__ = ["BodyState", "ProcessDepthSensor", "Rebuild", "Shot"]
