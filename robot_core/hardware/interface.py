"""The ``Hardware`` protocol: what a driver (the PyBullet sim, a fake, a real PhantomX) provides.

Measured state (:class:`SensorFrame`) and commanded action (:class:`JointCommand`) are separate,
timestamped types. A backend advances exactly one control period per :meth:`Hardware.step`:
the simulator steps its physics that long; a real driver sends the targets and returns the
latest readings, while robot-core's loop paces the wall clock.

Joint arrays are 18 long in the order of :mod:`robot_core.model` (leg RF RM RR LF LM LR, joint
coxa femur tibia); per-foot arrays are 6 long in leg order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from robot_core.hardware.health import HardwareHealth

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class HardwareInfo:
    """What a backend is and what it can do."""

    name: str
    control_period_s: float
    has_ground_truth: bool
    has_depth_camera: bool = False
    has_foot_sensors: bool = True


@dataclass(frozen=True)
class ImuReading:
    """Body orientation as a quaternion (x, y, z, w), angular rate in the body frame (rad/s) and
    specific force (accelerometer, m/s², body frame; ≈ (0, 0, +9.81) when level and still)."""

    quaternion_xyzw: tuple[float, float, float, float]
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
    ground_truth: GroundTruth | None = None
    extras: dict[str, object] = field(default_factory=dict)
    """Backend-specific readings later sensors add (depth image, FSR voltages)."""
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
