"""``SimHardware``: the :class:`~robot_core.hardware.Hardware` protocol on PyBullet (DIRECT mode).

Time: physics runs at a fixed ``config.sim.physics_rate_hz`` step; one :meth:`SimHardware.step`
is one control period ``1 / config.gait.rate_hz``, a whole number of physics substeps
(``config.sim.substeps``). ``stamp_s`` is sim time since the last reset (0 at the reset frame).

Actuators: each joint is PyBullet POSITION_CONTROL towards the commanded angle with the AX-12A
stall torque as force limit, ``config.sim.position_gain``/``velocity_gain``, and the servo's
no-load speed as the joint velocity limit. Targets are held until the next command; unless
``config.sim.ideal_sensors``, they are rounded to AX-12A ticks with a deadband of a few ticks
and the joint readback is quantised the same way (:mod:`sim.servo`).

Imperfect sensors by default (``config.sim.noise``, seeded per reset; ``ideal_sensors`` turns
them off): IMU noise, turn-on bias and bias drift (:mod:`sim.imu`), FSR noise and part spread
(:mod:`sim.fsr`), depth noise and dropouts (:func:`sim.backend.default_depth_effects`).

Sensors, in the frames of :mod:`robot_core.hardware.interface`:

- joints: angles (rad) and rates (rad/s) in joint order, as the joint encoders read them;
- IMU (a rate gyro and an accelerometer, no orientation): mean body rate over the period in
  the body frame; specific force ``R_world_body^T (a - g)`` in the body
  frame, with the base acceleration ``a`` finite-differenced over the control period
  (≈ (0, 0, +9.81) m/s² at rest);
- feet: normal force (N) on each foot sphere, averaged over the substeps of the period;
  ``extras[FOOT_SOLE_FORCE_KEY]`` the part of them the FSR under the sole feels (contacts
  within 45° of the foot's axis, along it): a push on the foot's side presses no sensor;
- ground truth: body pose and linear velocity (world), and ``non_foot_contacts``: every robot
  link other than a foot that touched anything (floor, box, platform) during the period; in a
  scene with a platform, ``extras["platform_rpy_rad"]`` is the plate's true (roll, pitch, yaw);
- plug-ins (:mod:`sim.sensors`): the FSRs fill ``fsr_voltage_v``, the camera ``depth``.
  :meth:`SimHardware.link_positions_m`, :meth:`~SimHardware.foot_positions_m` and
  :meth:`~SimHardware.link_aabbs_m` give every link's place in the world on demand.

The world's platform moves on its schedule in sim time (``stamp_s``), set before every physics
substep; it is level while a reset settles.

Everything is deterministic: a reset rebuilds the simulation, so the same seed and the same
commands give identical frames, in one instance or in two.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pybullet as p

from hexapod.sim.imu import ImuNoise
from hexapod.sim.model import RobotHandles, load_robot, robot_urdf
from hexapod.sim.scenes import Box, Scene, get_scene
from hexapod.sim.sensors import (
    FOOT_SOLE_FORCE_KEY,
    JOINT_TORQUE_KEY,
    PLATFORM_RPY_KEY,
    Reading,
    SimSensor,
)
from hexapod.sim.servo import ServoModel
from hexapod.sim.world import SimWorld
from robot_core.config import RobotConfig
from robot_core.errors import ConfigError, HardwareError
from robot_core.hardware import (
    GroundTruth,
    HardwareInfo,
    ImuReading,
    JointCommand,
    SensorFrame,
)
from robot_core.hardware.commands import checked_positions
from robot_core.hardware.interface import FloatArray
from robot_core.kinematics import BodyKinematics, standing_joint_angles
from robot_core.model import N_JOINTS, N_LEGS

#: Colour of boxes dropped while the sim runs (console tool, scenarios).
DROPPED_BOX_RGBA = (0.85, 0.55, 0.2, 1.0)

log = logging.getLogger(__name__)

GRAVITY_M_S2 = 9.81
SPAWN_CLEARANCE_M = 1e-4
"""Gap (m) between the lowest foot sphere and the floor when the robot is placed."""


_SOLE_CONE_COS = math.cos(math.radians(45.0))
"""A contact presses the FSR under the sole when its normal is within 45° of the foot's axis
(on flat ground the tibia leans 15–20°, on the 10° balance plates up to ≈ 30°); a contact on
the foot's side (a table's edge, a wall) misses the sensor. Inside the cone the sensor reads the
normal force's component along its axis."""


class SimHardware:
    """A simulated PhantomX in its own PyBullet DIRECT client.

    ``world`` (:class:`~sim.world.SimWorld`) adds and removes boxes at runtime; ``client_id``
    and ``robot_id`` let sensor plug-ins query PyBullet (``robot_id`` changes on every reset).
    """

    def __init__(
        self,
        config: RobotConfig,
        scene: str | Scene = "empty",
        sensors: Sequence[SimSensor] = (),
        seed: int | None = None,
    ) -> None:
        self.config = config
        self.period_s = config.gait.period_s
        self.substeps = config.sim.substeps(config.gait.rate_hz)
        self.physics_dt_s = 1.0 / config.sim.physics_rate_hz
        self.sensors: list[SimSensor] = list(sensors)
        self._kinematics = BodyKinematics(config)
        provided: list[Reading] = [r for s in self.sensors for r in s.provides]
        twice = sorted({r.value for r in provided if provided.count(r) > 1})
        if twice:
            raise ConfigError(f"more than one sim sensor plug-in fills {', '.join(twice)}")
        self._info = HardwareInfo(
            name="sim",
            control_period_s=self.period_s,
            has_ground_truth=True,
            has_depth_camera=Reading.DEPTH in provided,
            has_fsr=Reading.FSR_VOLTAGE in provided,
            has_foot_sensors=True,
        )
        self._tmpdir = tempfile.TemporaryDirectory(prefix="hexapod_sim_")
        self._urdf_path = Path(self._tmpdir.name) / "hexapod.urdf"
        self._urdf_path.write_text(robot_urdf(config))
        self._closed = False
        self.client_id, self.world = self._open_world(scene)
        n = N_JOINTS
        self._forces = [config.servo.stall_torque_nm] * n
        self._kp = [config.sim.position_gain] * n
        self._kd = [config.sim.velocity_gain] * n
        self._zero_velocity = [0.0] * n
        self.robot: RobotHandles
        self.rng = np.random.default_rng(seed)
        self._step_count = 0
        self._prev_velocity = np.zeros(3)
        self._sole_force_n: FloatArray = np.zeros(N_LEGS)
        self._sole_sum_n = [0.0] * N_LEGS
        self._foot_axes: list[FloatArray] = []
        self._prev_R: FloatArray | None = None
        noise = None if config.sim.ideal_sensors else config.sim.noise
        self.imu_noise = ImuNoise(noise, self.period_s)
        self.servos = ServoModel(noise)
        self.reset(standing_joint_angles(config), seed)

    def _open_world(self, scene: str | Scene) -> tuple[int, SimWorld]:
        """This robot's own PyBullet DIRECT client and world (:mod:`sim.shared` overrides it:
        a robot in a shared world joins that world's client)."""
        client_id = p.connect(p.DIRECT)
        if client_id < 0:
            raise HardwareError("cannot start a PyBullet DIRECT client")
        scene_data = get_scene(scene) if isinstance(scene, str) else scene
        return client_id, SimWorld(client_id, scene_data, self.config.sim.floor_friction)

    # -- Hardware protocol -----------------------------------------------------------------

    @property
    def info(self) -> HardwareInfo:
        return self._info

    @property
    def robot_id(self) -> int:
        """PyBullet body id of the robot (valid until the next reset)."""
        return self.robot.body_id

    def reset(self, joint_positions_rad: FloatArray, seed: int | None = None) -> SensorFrame:
        """Rebuild the world, stand the robot at the origin in ``joint_positions_rad``, settle.

        The body is placed level, facing +x, so that the lowest foot sphere touches the scene's
        start surface (``Scene.start_height_m`` above the floor), or the body plate rests on it
        if the pose lifts every foot. The robot then holds the pose for ``config.sim.settle_s``
        before the returned frame (``stamp_s`` = 0).
        """
        self._check_open()
        q = checked_positions(self.config.leg, joint_positions_rad)
        cid = self.client_id
        self.rng = np.random.default_rng(seed)
        self._rebuild_world()
        position_m, quaternion_xyzw = self._spawn_pose(q)
        self.robot = load_robot(cid, self._urdf_path, position_m, quaternion_xyzw=quaternion_xyzw)
        self._configure_dynamics()
        for joint, angle in zip(self.robot.joint_indices, q, strict=True):
            p.resetJointState(self.robot_id, joint, float(angle), 0.0, physicsClientId=cid)
        self._set_targets(self.servos.reset(q))
        self._prev_velocity = np.zeros(3)
        self._prev_R = None
        self.imu_noise.reset(np.random.default_rng(None if seed is None else seed + 7919))
        settle_ticks = math.ceil(self.config.sim.settle_s / self.period_s - 1e-9)
        forces: FloatArray = np.zeros(N_LEGS)
        contacts: tuple[str, ...] = ()
        for _ in range(settle_ticks):
            self._remember_motion()
            forces, contacts = self._advance(None)
        self._step_count = 0
        for sensor in self.sensors:
            sensor.reset(self)
        return self._read(forces, contacts)

    def _rebuild_world(self) -> None:
        """Rebuild the whole simulation for a reset (a shared world removes only this robot)."""
        cid = self.client_id
        p.resetSimulation(physicsClientId=cid)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_dt_s,
            deterministicOverlappingPairs=1,
            numSolverIterations=self.config.sim.solver_iterations,
            physicsClientId=cid,
        )
        p.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=cid)
        self.world.build()

    def _spawn_pose(
        self, q: FloatArray
    ) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """World position (m) and orientation (x, y, z, w) of the body at a reset: the origin,
        facing +x, at the height where the pose ``q`` stands on the start surface."""
        return (0.0, 0.0, self.world.start_height_m + self.spawn_height_m(q)), (0.0, 0.0, 0.0, 1.0)

    def step(self, command: JointCommand) -> SensorFrame:
        """Hold ``command``'s targets for one control period and read every sensor."""
        self._check_open()
        q = checked_positions(self.config.leg, command.positions_rad)
        self._set_targets(self.servos.goal(q))
        self._remember_motion()
        forces, contacts = self._advance(self.stamp_s)
        self._step_count += 1
        return self._read(forces, contacts)

    def close(self) -> None:
        """Disconnect the PyBullet client and delete the URDF; harmless when repeated."""
        if self._closed:
            return
        self._closed = True
        for sensor in self.sensors:  # a plug-in with a process of its own stops it
            close = getattr(sensor, "close", None)
            if callable(close):
                close()
        try:
            p.disconnect(physicsClientId=self.client_id)
        except p.error:  # the client is already gone
            log.debug("PyBullet client %d was already disconnected", self.client_id)
        self._tmpdir.cleanup()

    # -- SceneEditor: the world changes while it runs (robot_core.hardware.SceneEditor) ------

    def add_box(
        self,
        name: str,
        center_m: tuple[float, float, float],
        size_m: tuple[float, float, float],
        yaw_rad: float = 0.0,
    ) -> None:
        """Drop a static box into the world now (``ValueError`` for a taken name)."""
        try:
            box = Box(name, tuple(center_m), tuple(size_m), yaw_rad, color=DROPPED_BOX_RGBA)  # type: ignore[arg-type]
        except ConfigError as exc:
            raise ValueError(str(exc)) from exc
        self.world.add_box(box)

    def remove_box(self, name: str) -> None:
        """Remove a box now (``ValueError`` naming the boxes there are, for an unknown one)."""
        try:
            self.world.remove_box(name)
        except KeyError as exc:
            raise ValueError(exc.args[0]) from exc

    def __enter__(self) -> SimHardware:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    # -- helpers ------------------------------------------------------------------------------

    @property
    def stamp_s(self) -> float:
        """Sim time (s) since the last reset."""
        return self._step_count * self.period_s

    def spawn_height_m(self, q: FloatArray) -> float:
        """Body height (m) at which the pose ``q`` rests on the floor (see :meth:`reset`)."""
        lowest_foot = float(np.min(self._kinematics.fk(q)[:, 2]))
        on_feet = -lowest_foot + self.config.sim.foot_radius_m
        on_belly = self.config.body.thickness_m / 2.0
        return max(on_feet, on_belly) + SPAWN_CLEARANCE_M

    def link_positions_m(self) -> dict[str, FloatArray]:
        """Ground truth: the world position (m) of every link frame, by URDF link name.

        ``"body"`` is the body centre; ``"<LEG>_foot"`` the foot sphere's centre (the FK foot
        point); the others are the joint origins of the links (see :mod:`sim.model`).
        """
        self._check_open()
        cid, body = self.client_id, self.robot_id
        out = {"body": self._body_origin_m()}
        links = [i for i in self.robot.link_names if i >= 0]
        states = p.getLinkStates(body, links, computeForwardKinematics=True, physicsClientId=cid)
        for link, state in zip(links, states, strict=True):
            out[self.robot.link_names[link]] = np.asarray(state[4], dtype=np.float64)
        return out

    def foot_positions_m(self) -> FloatArray:
        """Ground truth: (6, 3) world positions (m) of the foot-sphere centres, leg order."""
        self._check_open()
        states = p.getLinkStates(
            self.robot_id,
            list(self.robot.foot_links),
            computeForwardKinematics=True,
            physicsClientId=self.client_id,
        )
        return np.array([s[4] for s in states], dtype=np.float64)

    def link_aabbs_m(self) -> dict[str, tuple[FloatArray, FloatArray]]:
        """Ground truth: every link's world axis-aligned bounding box (min, max corners, m).

        The boxes enclose the collision shapes (PyBullet adds a small margin), so "no part of
        the robot left the table top" is ``max over links of aabb_min.z > table height − ε``.
        """
        self._check_open()
        out: dict[str, tuple[FloatArray, FloatArray]] = {}
        for link, name in self.robot.link_names.items():
            lo, hi = p.getAABB(self.robot_id, link, physicsClientId=self.client_id)
            out[name] = (np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64))
        return out

    def _body_origin_m(self) -> FloatArray:
        """World position (m) of the body link frame (PyBullet reports the inertial frame)."""
        cid, body = self.client_id, self.robot_id
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=cid)
        info = p.getDynamicsInfo(body, -1, physicsClientId=cid)
        inv_pos, inv_orn = p.invertTransform(info[3], info[4])
        origin, _ = p.multiplyTransforms(pos, orn, inv_pos, inv_orn)
        return np.asarray(origin, dtype=np.float64)

    def _check_open(self) -> None:
        if self._closed:
            raise HardwareError("the simulator is closed")

    def _configure_dynamics(self) -> None:
        cid, body, sim = self.client_id, self.robot_id, self.config.sim
        for joint in self.robot.joint_indices:
            p.changeDynamics(
                body,
                joint,
                maxJointVelocity=self.config.servo.no_load_speed_rad_s,
                physicsClientId=cid,
            )
        for foot in self.robot.foot_links:
            p.changeDynamics(
                body,
                foot,
                lateralFriction=sim.foot_friction,
                contactStiffness=sim.foot_contact_stiffness,
                contactDamping=sim.foot_contact_damping,
                frictionAnchor=True,
                physicsClientId=cid,
            )

    def _set_targets(self, q: FloatArray) -> None:
        p.setJointMotorControlArray(
            self.robot_id,
            self.robot.joint_indices,
            p.POSITION_CONTROL,
            targetPositions=q.tolist(),
            targetVelocities=self._zero_velocity,
            forces=self._forces,
            positionGains=self._kp,
            velocityGains=self._kd,
            physicsClientId=self.client_id,
        )

    def _advance(self, start_s: float | None) -> tuple[FloatArray, tuple[str, ...]]:
        """Run one control period of physics from sim time ``start_s`` (``None``: settling,
        the platform stays level); mean foot forces (N) and non-foot contacts."""
        forces = [0.0] * N_LEGS
        touched: set[int] = set()
        self._start_contacts()
        for k in range(self.substeps):
            t_s = 0.0 if start_s is None else start_s + (k + 1) * self.physics_dt_s
            self.world.drive(t_s)
            p.stepSimulation(physicsClientId=self.client_id)
            self._collect_contacts(forces, touched)
        return self._contact_result(forces, touched)

    def _start_contacts(self) -> None:
        """Begin a control period's contacts: each foot's axis (its link's +z, up the tibia)
        at the start of the period, and no force under the soles yet."""
        feet = p.getLinkStates(
            self.robot_id, list(self.robot.foot_links), physicsClientId=self.client_id
        )
        self._foot_axes = [
            np.array(p.getMatrixFromQuaternion(s[5])).reshape(3, 3)[:, 2] for s in feet
        ]
        self._sole_sum_n = [0.0] * N_LEGS

    def _collect_contacts(self, forces: list[float], touched: set[int]) -> None:
        """Add this substep's contacts: normal force per foot into ``forces`` (leg order) and
        the part under its sole (within 45° of the foot's axis), the other touching links into
        ``touched``."""
        slot = self.robot.foot_slot
        for contact in p.getContactPoints(bodyA=self.robot_id, physicsClientId=self.client_id):
            link = contact[3]
            i = slot.get(link)
            if i is None:
                touched.add(link)
            else:
                forces[i] += contact[9]
                # contact[7]: the normal on the other body, pointing at the foot.
                along = float(np.dot(contact[7], self._foot_axes[i]))
                if along >= _SOLE_CONE_COS:
                    self._sole_sum_n[i] += contact[9] * along

    def _contact_result(
        self, forces: list[float], touched: set[int]
    ) -> tuple[FloatArray, tuple[str, ...]]:
        """Mean foot forces (N) over a period's substeps and the names of the touching links."""
        names = tuple(sorted(self.robot.link_names[link] for link in touched))
        self._sole_force_n = np.asarray(self._sole_sum_n) / self.substeps
        return np.asarray(forces) / self.substeps, names

    def _remember_motion(self) -> None:
        """Base velocity and attitude at the start of a period, for the IMU's averages."""
        self._prev_velocity = self._base_velocity()[0]
        _, quat = p.getBasePositionAndOrientation(self.robot_id, physicsClientId=self.client_id)
        self._prev_R = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)

    def _base_velocity(self) -> tuple[FloatArray, FloatArray]:
        linear, angular = p.getBaseVelocity(self.robot_id, physicsClientId=self.client_id)
        return np.asarray(linear), np.asarray(angular)

    def _read(self, foot_forces: FloatArray, contacts: tuple[str, ...]) -> SensorFrame:
        cid, body = self.client_id, self.robot_id
        states = p.getJointStates(body, self.robot.joint_indices, physicsClientId=cid)
        q, dq = self.servos.read(np.array([s[0] for s in states]), np.array([s[1] for s in states]))
        torque = np.array([s[3] for s in states])
        position, quat = p.getBasePositionAndOrientation(body, physicsClientId=cid)
        linear, angular = self._base_velocity()
        R = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        acceleration = (linear - self._prev_velocity) / self.period_s
        specific_force = R.T @ (acceleration + np.array([0.0, 0.0, GRAVITY_M_S2]))
        # A rate gyro integrates: the mean body rate over the period, from the attitude change
        # (an instantaneous sample aliases the gait's contact impulses: −35 % on a turn).
        if self._prev_R is None:
            gyro = R.T @ angular
        else:
            gyro = mean_body_rate(self._prev_R, R, self.period_s)
        gyro, specific_force = self.imu_noise.apply(gyro, specific_force)
        quaternion = (float(quat[0]), float(quat[1]), float(quat[2]), float(quat[3]))
        frame = SensorFrame(
            stamp_s=self.stamp_s,
            joint_positions_rad=q,
            joint_velocities_rad_s=dq,
            imu=ImuReading(
                angular_velocity_rad_s=(float(gyro[0]), float(gyro[1]), float(gyro[2])),
                linear_acceleration_m_s2=(
                    float(specific_force[0]),
                    float(specific_force[1]),
                    float(specific_force[2]),
                ),
            ),
            foot_force_n=foot_forces,
            ground_truth=GroundTruth(
                position_m=(float(position[0]), float(position[1]), float(position[2])),
                quaternion_xyzw=quaternion,
                linear_velocity_m_s=(float(linear[0]), float(linear[1]), float(linear[2])),
                non_foot_contacts=contacts,
            ),
            extras={JOINT_TORQUE_KEY: torque, FOOT_SOLE_FORCE_KEY: self._sole_force_n.copy()},
        )
        if self.world.platform is not None:
            frame.extras[PLATFORM_RPY_KEY] = np.array(self.world.platform.rpy_rad())
        for sensor in self.sensors:
            readings = sensor.read(self, frame)
            frame.extras.update(readings.extras)
            if readings.depth is not None or readings.fsr_voltage_v is not None:
                frame = dataclasses.replace(
                    frame,
                    depth=readings.depth if readings.depth is not None else frame.depth,
                    fsr_voltage_v=(
                        readings.fsr_voltage_v
                        if readings.fsr_voltage_v is not None
                        else frame.fsr_voltage_v
                    ),
                )
        return frame


def mean_body_rate(R_start: FloatArray, R_end: FloatArray, dt_s: float) -> FloatArray:
    """Mean angular velocity (rad/s, body frame) turning ``R_start`` into ``R_end`` in ``dt_s``."""
    R_rel = R_start.T @ R_end
    cos_angle = float(np.clip((np.trace(R_rel) - 1.0) / 2.0, -1.0, 1.0))
    angle = math.acos(cos_angle)
    vee = 0.5 * np.array(
        [R_rel[2, 1] - R_rel[1, 2], R_rel[0, 2] - R_rel[2, 0], R_rel[1, 0] - R_rel[0, 1]]
    )
    scale = 1.0 if angle < 1e-9 else angle / math.sin(angle)
    return np.asarray(vee * scale / dt_s)
