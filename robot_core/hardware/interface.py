"""The ``Hardware`` protocol: what a driver (the PyBullet sim, a fake, a real PhantomX) provides.

Measured state (:class:`SensorFrame`) and commanded action (:class:`JointCommand`) are separate,
timestamped types. A backend advances exactly one control period per :meth:`Hardware.step`:
the simulator steps its physics that long; a real driver sends the targets and returns the
latest readings, while robot-core's loop paces the wall clock.

Joint arrays are 18 long in the order of :mod:`robot_core.model` (leg RF RM RR LF LM LR, joint
coxa femur tibia); per-foot arrays are 6 long in leg order.

Every reading robot-core uses is a typed field of :class:`SensorFrame` (joints, IMU rates and
specific force, foot forces, FSR voltages, depth image): a driver fills exactly these, and the
conformance checker (tests/hardware/conformance.py) checks exactly these. The IMU is what an
MPU-6050-class part measures — a rate gyro and an accelerometer, no orientation: robot-core
estimates its attitude itself (:mod:`robot_core.estimation.attitude`). What only a simulator
knows stays in :attr:`SensorFrame.ground_truth`, which robot-core's control never reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from robot_core.hardware.health import HardwareHealth

# The depth frame type is perception's (pure, no hardware import), part of this contract.
from robot_core.perception.camera_model import DepthImage

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "DepthImage",
    "FloatArray",
    "GroundTruth",
    "Hardware",
    "HardwareInfo",
    "ImuReading",
    "JointCommand",
    "SceneEditor",
    "SensorFrame",
]


@dataclass(frozen=True)
class HardwareInfo:
    """What a backend is and what it can do."""

    name: str
    control_period_s: float
    has_ground_truth: bool
    has_depth_camera: bool = False
    """Frames carry ``SensorFrame.depth`` at the camera rate."""
    has_foot_sensors: bool = True
    """``SensorFrame.foot_force_n`` (or the FSRs) tell a foot on the ground."""
    has_fsr: bool = False
    """Every frame carries ``SensorFrame.fsr_voltage_v``."""
    is_real: bool = False
    """A physical robot: robot-core refuses a reset (nobody can respawn it)."""
    joints_read_every_tick: bool = True
    """Every frame's 18 joint positions were read in that control period. False where a bus
    reads them round robin (the AX-12A bus: a few servos a tick), so most are a few ticks old:
    robot-core then fits odometry to the commanded feet, not to the stale readback."""


@dataclass(frozen=True)
class ImuReading:
    """One sample of a 6-axis IMU (MPU-6050 class), both in the body frame (x fwd, y left, z up).

    ``angular_velocity_rad_s``: the rate gyro (rad/s), bias and noise included.
    ``linear_acceleration_m_s2``: the accelerometer's specific force (m/s²), ≈ (0, 0, +9.81)
    when level and still. There is deliberately no orientation: a real part does not give one.
    """

    angular_velocity_rad_s: tuple[float, float, float]
    linear_acceleration_m_s2: tuple[float, float, float]


@dataclass(frozen=True)
class GroundTruth:
    """What only a simulator knows: the true body pose in the world frame and contact events."""

    position_m: tuple[float, float, float]
    quaternion_xyzw: tuple[float, float, float, float]
    linear_velocity_m_s: tuple[float, float, float]
    non_foot_contacts: tuple[str, ...] = ()
    """Names of robot links other than the feet that touch the floor or an obstacle."""


@dataclass(frozen=True)
class SensorFrame:
    """One reading of every sensor, taken at ``stamp_s`` (backend time, seconds)."""

    stamp_s: float
    joint_positions_rad: FloatArray
    joint_velocities_rad_s: FloatArray
    imu: ImuReading
    foot_force_n: FloatArray
    """Normal force on each foot (N), in leg order."""
    fsr_voltage_v: FloatArray | None = None
    """(6,) analog input (V) of each foot's FSR divider, leg order; NaN for a foot without a
    sensor; ``None`` for a backend without FSRs (robot-core then thresholds ``foot_force_n``)."""
    depth: DepthImage | None = None
    """The depth image captured since the previous frame, or ``None`` (camera rate < tick)."""
    ground_truth: GroundTruth | None = None
    """Simulator truth; only scenarios, benchmarks and the console's truth readout read it."""
    extras: dict[str, object] = field(default_factory=dict)
    """Readings only one backend has and robot-core never reads (the sim's joint torques, raw
    FSR ADC counts, a platform's true attitude). Never the contract's readings."""
    health: HardwareHealth | None = None
    """Servo faults and battery voltage, from backends that measure them (a real servo bus)."""


@dataclass(frozen=True)
class JointCommand:
    """Position targets for the 18 joints (rad), already checked against the joint limits."""

    stamp_s: float
    positions_rad: FloatArray


@runtime_checkable
class Hardware(Protocol):
    """A robot robot-core can drive: real, simulated or fake."""

    @property
    def info(self) -> HardwareInfo: ...

    def reset(self, joint_positions_rad: FloatArray, seed: int | None = None) -> SensorFrame:
        """Put the robot in the given joint pose (standing on the floor) and read the sensors."""
        ...

    def step(self, command: JointCommand) -> SensorFrame:
        """Apply ``command``, advance one control period, read the sensors."""
        ...

    def close(self) -> None:
        """Release every resource; calling it twice is harmless."""
        ...


@runtime_checkable
class SceneEditor(Protocol):
    """A backend whose world can be changed while it runs (the simulator): boxes by name."""

    def add_box(
        self,
        name: str,
        center_m: tuple[float, float, float],
        size_m: tuple[float, float, float],
        yaw_rad: float = 0.0,
    ) -> None:
        """Add a static box; raises ``ValueError`` for a taken name or a bad size."""
        ...

    def remove_box(self, name: str) -> None:
        """Remove a box; raises ``ValueError`` naming the box when there is none."""
        ...
