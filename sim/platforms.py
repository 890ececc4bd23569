"""A tilting platform in PyBullet: a fixed-base multibody with a pitch and a roll joint.

Structure (all at the pivot, the centre of the plate's top surface):

- base: massless, no collision, fixed in the world at ``Platform.pivot_m``;
- link 0 (``pitch``): a small massless-looking gimbal, revolute about world +y;
- link 1 (``plate``): the plate's box (collision below the pivot), revolute about the gimbal's
  +x, so the plate's orientation is ``R_y(pitch) · R_x(roll)`` — roll and pitch of the ZYX
  convention with zero yaw.

Both joints are position controlled towards the motion's angle *and* rate at the end of each
physics substep, with a force limit far above anything the robot can push, so the plate follows
its schedule to well under 0.1° while the robot's feet see a moving, rigid surface (PyBullet
computes the contact with the link's true velocity, so friction holds the feet as on a floor).
"""

from __future__ import annotations

import pybullet as p

from hexapod.sim.scenes import Platform

PLATE_MASS_KG = 5.0
GIMBAL_MASS_KG = 0.5
JOINT_FORCE_NM = 5000.0
"""Force limit of the platform's joint motors (N·m): rigid against a 1.8 kg robot."""
POSITION_GAIN = 1.0
VELOCITY_GAIN = 1.0


class PlatformBody:
    """One :class:`~sim.scenes.Platform` built in the PyBullet client ``client_id``."""

    PITCH_JOINT = 0
    ROLL_JOINT = 1

    def __init__(self, client_id: int, platform: Platform, friction: float) -> None:
        self.client_id = client_id
        self.platform = platform
        cid = client_id
        half = tuple(s / 2.0 for s in platform.size_m)
        below = (0.0, 0.0, -half[2])
        collision = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=half, collisionFramePosition=below, physicsClientId=cid
        )
        visual = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=half,
            rgbaColor=platform.color,
            visualFramePosition=below,
            physicsClientId=cid,
        )
        identity = (0.0, 0.0, 0.0, 1.0)
        self.body_id: int = p.createMultiBody(
            baseMass=0.0,
            basePosition=platform.pivot_m,
            linkMasses=[GIMBAL_MASS_KG, PLATE_MASS_KG],
            linkCollisionShapeIndices=[-1, collision],
            linkVisualShapeIndices=[-1, visual],
            linkPositions=[(0.0, 0.0, 0.0), (0.0, 0.0, 0.0)],
            linkOrientations=[identity, identity],
            linkInertialFramePositions=[(0.0, 0.0, 0.0), below],
            linkInertialFrameOrientations=[identity, identity],
            linkParentIndices=[0, 1],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_REVOLUTE],
            linkJointAxis=[(0.0, 1.0, 0.0), (1.0, 0.0, 0.0)],
            useMaximalCoordinates=False,
            physicsClientId=cid,
        )
        p.changeDynamics(
            self.body_id,
            self.ROLL_JOINT,
            lateralFriction=friction,
            linearDamping=0.0,
            angularDamping=0.0,
            physicsClientId=cid,
        )
        p.changeDynamics(
            self.body_id,
            self.PITCH_JOINT,
            linearDamping=0.0,
            angularDamping=0.0,
            physicsClientId=cid,
        )
        self.drive(0.0)

    def drive(self, t_s: float) -> None:
        """Set the joint targets to the motion's angles and rates at sim time ``t_s``."""
        (roll, pitch), (roll_rate, pitch_rate) = self.platform.motion.state(t_s)
        p.setJointMotorControlArray(
            self.body_id,
            [self.PITCH_JOINT, self.ROLL_JOINT],
            p.POSITION_CONTROL,
            targetPositions=[pitch, roll],
            targetVelocities=[pitch_rate, roll_rate],
            forces=[JOINT_FORCE_NM, JOINT_FORCE_NM],
            positionGains=[POSITION_GAIN, POSITION_GAIN],
            velocityGains=[VELOCITY_GAIN, VELOCITY_GAIN],
            physicsClientId=self.client_id,
        )

    def rpy_rad(self) -> tuple[float, float, float]:
        """The plate's true roll, pitch, yaw (rad, ZYX, world) as simulated now."""
        state = p.getLinkState(
            self.body_id,
            self.ROLL_JOINT,
            computeForwardKinematics=True,
            physicsClientId=self.client_id,
        )
        roll, pitch, yaw = p.getEulerFromQuaternion(state[5], physicsClientId=self.client_id)
        return float(roll), float(pitch), float(yaw)

    def target_rpy_rad(self, t_s: float) -> tuple[float, float, float]:
        """Where the schedule wants the plate at sim time ``t_s`` (roll, pitch, 0)."""
        (roll, pitch), _ = self.platform.motion.state(t_s)
        return roll, pitch, 0.0

    def reached_within_rad(self, t_s: float) -> float:
        """Largest error (rad) of the plate's roll or pitch against the schedule at ``t_s``."""
        actual = self.rpy_rad()
        target = self.target_rpy_rad(t_s)
        return max(abs(actual[0] - target[0]), abs(actual[1] - target[1]))
