"""Several robots in ONE PyBullet world: they see each other and their contacts are real.

:class:`SharedWorld` owns one DIRECT client with one scene; :meth:`SharedWorld.add_robot` puts a
robot body in it at a :class:`~sim.start_poses.StartPose` and returns its
:class:`SharedSimRobot`, a full :class:`~robot_core.hardware.Hardware` backend (the
:class:`~sim.hardware.SimHardware` of that body: servos, IMU, FSRs, depth camera) that one
robot-core drives. Each robot's depth camera renders the whole client, so it sees the other
robots' bodies; contacts between robots are PyBullet contacts (a leg touching another robot
shows in ``non_foot_contacts``, a foot standing on one in the foot force).

Time — a lockstep gate. A robot's :meth:`SharedSimRobot.step` sets its targets and waits until
every robot in the world has handed in its command for this tick; the last to arrive steps the
physics one control period for everyone, then each robot reads its own sensors. So robots
driven by their own control loops (each on its own thread, as in ``hexapod demo --robots N
--shared-world``) advance together at the pace of the slowest, and a test that steps them from
threads is deterministic. A robot that does not arrive within ``gate_timeout_s`` (a stalled
loop) is left behind: the others step without it (its joints hold their targets) and a warning
is logged.

Frames: each robot works in its own start frame, as a robot alone in its world does: its ground
truth (``SensorFrame.ground_truth``), its :attr:`SharedSimRobot.scene` (the boxes) and the boxes
its console adds are in that frame; :attr:`SharedSimRobot.start_pose_world` places it in the
shared world. :meth:`~sim.hardware.SimHardware.link_positions_m` and the other link queries stay
in the world frame. A reset respawns only that robot at its start (the world keeps stepping
for the settle; the others hold their joints meanwhile).

Thread safety: every PyBullet call of a shared robot's ``step``/``reset``/box edit holds the
world's lock; call the link queries only from the thread that steps, or with
:attr:`SharedWorld.lock` held.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
from collections.abc import Sequence

import numpy as np
import pybullet as p

from hexapod.sim.hardware import GRAVITY_M_S2, SimHardware
from hexapod.sim.scenes import Scene, get_scene
from hexapod.sim.sensors import SimSensor
from hexapod.sim.start_poses import StartPose
from hexapod.sim.world import SimWorld
from robot_core.config import RobotConfig
from robot_core.errors import ConfigError, HardwareError
from robot_core.hardware import GroundTruth, JointCommand, SensorFrame
from robot_core.hardware.commands import checked_positions
from robot_core.hardware.interface import FloatArray
from robot_core.model import N_LEGS

log = logging.getLogger(__name__)

GATE_TIMEOUT_S = 1.0
"""How long robots wait at the tick gate for one that does not come before stepping without it."""


class SharedWorld:
    """One PyBullet client, one scene, any number of robots stepped in lockstep."""

    def __init__(
        self,
        config: RobotConfig,
        scene: str | Scene = "empty",
        gate_timeout_s: float = GATE_TIMEOUT_S,
    ) -> None:
        if not gate_timeout_s > 0.0:
            raise ConfigError(f"gate_timeout_s must be > 0, not {gate_timeout_s}")
        self.config = config
        self.gate_timeout_s = gate_timeout_s
        self.substeps = config.sim.substeps(config.gait.rate_hz)
        self.physics_dt_s = 1.0 / config.sim.physics_rate_hz
        self.lock = threading.Condition(threading.RLock())
        """Held for every PyBullet call on this client; robots wait on it at the tick gate."""
        self.client_id: int = p.connect(p.DIRECT)
        if self.client_id < 0:
            raise HardwareError("cannot start a PyBullet DIRECT client")
        self._closed = False
        scene_data = get_scene(scene) if isinstance(scene, str) else scene
        self.world = SimWorld(self.client_id, scene_data, config.sim.floor_friction)
        cid = self.client_id
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_dt_s,
            deterministicOverlappingPairs=1,
            numSolverIterations=config.sim.solver_iterations,
            physicsClientId=cid,
        )
        p.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=cid)
        self.world.build()
        self._robots: list[SharedSimRobot] = []
        self._arrived: set[int] = set()
        self._tick = 0
        self._physics_steps = 0
        self.left_behind = 0
        """Ticks stepped without every robot (one timed out at the gate)."""
        self._stopping = False

    # -- robots -----------------------------------------------------------------------------

    @property
    def robots(self) -> tuple[SharedSimRobot, ...]:
        """The robots in the world now, in the order they were added."""
        with self.lock:
            return tuple(self._robots)

    @property
    def time_s(self) -> float:
        """Physics time (s) since the world was built (drives a scene's platform)."""
        return self._physics_steps * self.physics_dt_s

    def add_robot(
        self,
        config: RobotConfig,
        start: StartPose | None = None,
        sensors: Sequence[SimSensor] = (),
        seed: int | None = None,
    ) -> SharedSimRobot:
        """Spawn a robot at ``start`` (default: the origin, facing +x; standing, settled) and
        return its hardware backend.

        ``config`` is that robot's (its own id, noise, …); its physics and control rates must be
        the world's. ``sensors`` are its plug-ins (:func:`sim.backend.sim_plugins`).
        """
        self._check_open()
        start = start if start is not None else StartPose()
        ours = self.config
        for name, mine, world in (
            ("sim.physics_rate_hz", config.sim.physics_rate_hz, ours.sim.physics_rate_hz),
            ("gait.rate_hz", config.gait.rate_hz, ours.gait.rate_hz),
            ("sim.solver_iterations", config.sim.solver_iterations, ours.sim.solver_iterations),
        ):
            if mine != world:
                raise ConfigError(
                    f"robot {config.robot_id!r}: {name} = {mine} differs from the shared "
                    f"world's {world}: every robot in one world steps at the same rates"
                )
        with self.lock:
            robot = SharedSimRobot(self, config, start, sensors, seed)
            self._robots.append(robot)
            self.lock.notify_all()
        log.info(
            "robot %s joined the shared world at (%.2f, %.2f) m, yaw %.0f°",
            config.robot_id, start.x_m, start.y_m, math.degrees(start.yaw_rad),
        )  # fmt: skip
        return robot

    def stop_waiting(self) -> None:
        """From now on nobody waits at the gate (each step steps the world at once): call it
        when the control loops are stopping, so a loop that already ended holds no one up."""
        with self.lock:
            self._stopping = True
            self.lock.notify_all()

    def _leave(self, robot: SharedSimRobot) -> None:
        with self.lock:
            if robot in self._robots:
                self._robots.remove(robot)
                self._arrived.discard(id(robot))
                if not self._closed:
                    p.removeBody(robot.robot_id, physicsClientId=self.client_id)
            self.lock.notify_all()  # the others may now all be at the gate

    # -- time -------------------------------------------------------------------------------

    def _gate(self, robot: SharedSimRobot) -> tuple[FloatArray, tuple[str, ...]]:
        """``robot`` has set its targets: wait for the others, step, return its contacts.

        Called with :attr:`lock` held (waiting releases it)."""
        tick = self._tick
        self._arrived.add(id(robot))
        while self._tick == tick:
            if self._stopping or all(id(r) in self._arrived for r in self._robots):
                self._advance([*self._robots])
                break
            if not self.lock.wait(self.gate_timeout_s) and self._tick == tick:
                missing = [r.config.robot_id for r in self._robots if id(r) not in self._arrived]
                log.warning("shared world: stepping without %s (late at the gate)", missing)
                self.left_behind += 1
                self._advance([*self._robots])
                break
        return robot._tick_contacts

    def _advance(self, robots: list[SharedSimRobot]) -> None:
        """One tick of the gate: a control period of physics, contacts for ``robots``, and
        every robot waiting at the gate goes on."""
        self._step_physics(robots)
        self._tick += 1
        self._arrived.clear()
        self.lock.notify_all()

    def _step_physics(self, robots: list[SharedSimRobot]) -> None:
        """One control period of physics for the whole world; contacts for ``robots``."""
        forces = {id(r): [0.0] * N_LEGS for r in robots}
        touched: dict[int, set[int]] = {id(r): set() for r in robots}
        for r in robots:
            r._start_contacts()
        for _ in range(self.substeps):
            self._physics_steps += 1
            self.world.drive(self.time_s)
            p.stepSimulation(physicsClientId=self.client_id)
            for r in robots:
                r._collect_contacts(forces[id(r)], touched[id(r)])
        for r in robots:
            r._tick_contacts = r._contact_result(forces[id(r)], touched[id(r)])

    # -- lifecycle --------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise HardwareError("the shared world is closed")

    def close(self) -> None:
        """Close every robot still in the world and disconnect the client (idempotent)."""
        with self.lock:
            if self._closed:
                return
            for robot in list(self._robots):
                robot.close()
            self._closed = True
            try:
                p.disconnect(physicsClientId=self.client_id)
            except p.error:
                log.debug("PyBullet client %d was already disconnected", self.client_id)
            self.lock.notify_all()

    def __enter__(self) -> SharedWorld:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()


class SharedSimRobot(SimHardware):
    """One robot's hardware in a :class:`SharedWorld` (made by :meth:`SharedWorld.add_robot`)."""

    def __init__(
        self,
        shared: SharedWorld,
        config: RobotConfig,
        start: StartPose,
        sensors: Sequence[SimSensor],
        seed: int | None,
    ) -> None:
        self._shared = shared
        self.start = start
        self._loaded = False
        self._tick_contacts: tuple[FloatArray, tuple[str, ...]] = (np.zeros(N_LEGS), ())
        with shared.lock:
            super().__init__(config, shared.world.scene, sensors, seed)

    @property
    def shared_world(self) -> SharedWorld:
        return self._shared

    @property
    def start_pose_world(self) -> tuple[float, float, float]:
        """This robot's start frame in the shared world: (x m, y m, yaw rad)."""
        return (self.start.x_m, self.start.y_m, self.start.yaw_rad)

    @property
    def scene(self) -> Scene:
        """The shared world's scene as it is now, its boxes in this robot's start frame."""
        with self._shared.lock:
            scene = self.world.scene
        boxes = []
        for box in scene.boxes:
            x, y = self.start.to_start(box.center_m[0], box.center_m[1])
            boxes.append(
                dataclasses.replace(
                    box,
                    center_m=(x, y, box.center_m[2]),
                    yaw_rad=_wrap(box.yaw_rad - self.start.yaw_rad),
                )
            )
        return dataclasses.replace(scene, boxes=tuple(boxes))

    # -- the SimHardware hooks ----------------------------------------------------------------

    def _open_world(self, scene: str | Scene) -> tuple[int, SimWorld]:
        return self._shared.client_id, self._shared.world

    def _rebuild_world(self) -> None:
        """Only this robot leaves (to be spawned again); the world and the others stay."""
        if self._loaded:
            p.removeBody(self.robot_id, physicsClientId=self.client_id)
        self._loaded = True

    def _spawn_pose(
        self, q: FloatArray
    ) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        z = self.world.start_height_m + self.spawn_height_m(q)
        return (self.start.x_m, self.start.y_m, z), self.start.quaternion_xyzw()

    def _advance(self, start_s: float | None) -> tuple[FloatArray, tuple[str, ...]]:
        """A settle period at a reset: the whole world steps (the others hold their joints);
        not a tick of the gate (robots waiting there go on waiting for this one)."""
        self._shared._step_physics([self])
        return self._tick_contacts

    # -- Hardware protocol --------------------------------------------------------------------

    def reset(self, joint_positions_rad: FloatArray, seed: int | None = None) -> SensorFrame:
        """Respawn this robot at its start, standing in ``joint_positions_rad``, settled."""
        with self._shared.lock:
            self._shared._check_open()
            return super().reset(joint_positions_rad, seed)

    def step(self, command: JointCommand) -> SensorFrame:
        """Hold ``command`` for one control period of the shared world, then read the sensors
        (waits at the gate until every robot in the world handed in its command)."""
        self._check_open()
        q = checked_positions(self.config.leg, command.positions_rad)
        with self._shared.lock:
            self._shared._check_open()
            self._set_targets(self.servos.goal(q))
            self._remember_motion()
            forces, contacts = self._shared._gate(self)
            self._step_count += 1
            return self._read(forces, contacts)

    def close(self) -> None:
        """Leave the world (the body is removed; the world goes on with the others)."""
        if self._closed:
            return
        self._shared._leave(self)
        self._closed = True
        self._tmpdir.cleanup()

    def add_box(
        self,
        name: str,
        center_m: tuple[float, float, float],
        size_m: tuple[float, float, float],
        yaw_rad: float = 0.0,
    ) -> None:
        """Drop a box given in this robot's start frame into the shared world (all see it)."""
        x, y = self.start.to_world(center_m[0], center_m[1])
        with self._shared.lock:
            super().add_box(name, (x, y, center_m[2]), size_m, _wrap(yaw_rad + self.start.yaw_rad))

    def remove_box(self, name: str) -> None:
        with self._shared.lock:
            super().remove_box(name)

    def _read(self, foot_forces: FloatArray, contacts: tuple[str, ...]) -> SensorFrame:
        frame = super()._read(foot_forces, contacts)
        truth = frame.ground_truth
        if truth is None:
            return frame
        return dataclasses.replace(frame, ground_truth=self._in_start_frame(truth))

    def _in_start_frame(self, truth: GroundTruth) -> GroundTruth:
        s = self.start
        inv_pos, inv_orn = p.invertTransform((s.x_m, s.y_m, 0.0), s.quaternion_xyzw())
        pos, orn = p.multiplyTransforms(inv_pos, inv_orn, truth.position_m, truth.quaternion_xyzw)
        c, sn = math.cos(s.yaw_rad), math.sin(s.yaw_rad)
        vx, vy, vz = truth.linear_velocity_m_s
        return dataclasses.replace(
            truth,
            position_m=(float(pos[0]), float(pos[1]), float(pos[2])),
            quaternion_xyzw=(float(orn[0]), float(orn[1]), float(orn[2]), float(orn[3])),
            linear_velocity_m_s=(c * vx + sn * vy, -sn * vx + c * vy, vz),
        )


def _wrap(angle_rad: float) -> float:
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))
