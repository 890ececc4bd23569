"""The seam for simulated sensors beyond the built-in joints, IMU and foot forces.

A sensor plug-in is handed to :class:`~sim.hardware.SimHardware`; after every reset and every
control step the simulator reads it and puts what it returns (:class:`SensorReadings`) into that
frame: the contract's typed fields (:attr:`~robot_core.hardware.SensorFrame.depth`,
:attr:`~robot_core.hardware.SensorFrame.fsr_voltage_v`) and, for readings only the sim has,
:attr:`~robot_core.hardware.SensorFrame.extras`. A plug-in finds the robot and the world through
the simulator it is given (``sim.client_id``, ``sim.robot_id``, ``sim.world``, ``sim.rng`` for
seeded noise, ``sim.robot.link_names`` for link indices). PyBullet body ids change on every
reset (the simulation is rebuilt), so a plug-in must look them up in :meth:`SimSensor.reset`,
not in its constructor.

Extras keys name sim-only readings with units like every other field; robot-core reads none.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from hexapod.sim.world import SimWorld
from robot_core.hardware import DepthImage, SensorFrame
from robot_core.hardware.interface import FloatArray

PLATFORM_RPY_KEY = "platform_rpy_rad"
"""Extras key the simulator fills in scenes with a platform: its true (roll, pitch, yaw) (rad)."""
JOINT_TORQUE_KEY = "joint_torque_nm"
"""Extras key the simulator itself fills: the motor torque of each joint (N·m, joint order)."""
FOOT_SOLE_FORCE_KEY = "foot_sole_force_n"
"""Extras key the simulator itself fills: (6,) per foot, what a force sensor under the sole
feels (N, leg order, averaged over the period): the contacts whose normal is within 45° of the
foot's own axis (up the tibia), their normal force along that axis. A foot pressed sideways
against a table's edge or a wall feels nothing there, while ``SensorFrame.foot_force_n`` (the
true normal force, any direction) reads it in full."""


class Reading(enum.Enum):
    """A typed field of :class:`~robot_core.hardware.SensorFrame` a plug-in can fill."""

    DEPTH = "depth"
    FSR_VOLTAGE = "fsr_voltage_v"


@dataclass(frozen=True)
class SensorReadings:
    """What one plug-in measured for one frame; ``None`` fields are left as they were."""

    depth: DepthImage | None = None
    fsr_voltage_v: FloatArray | None = None
    extras: Mapping[str, object] = field(default_factory=dict)


NO_READINGS = SensorReadings()


class SimView(Protocol):
    """What a plug-in may use of the simulator (:class:`~sim.hardware.SimHardware` is one);
    defined here so that plug-ins never import the simulator that imports them."""

    @property
    def client_id(self) -> int: ...

    @property
    def robot_id(self) -> int:
        """The robot's PyBullet body id (changes on every reset)."""
        ...

    @property
    def rng(self) -> np.random.Generator:
        """The simulator's seeded generator (plug-ins draw their own noise stream from it)."""
        ...

    @property
    def world(self) -> SimWorld: ...


@runtime_checkable
class SimSensor(Protocol):
    """A simulated sensor read once per control step."""

    @property
    def provides(self) -> frozenset[Reading]:
        """The typed frame fields this sensor fills (at most one plug-in per field)."""
        ...

    def reset(self, sim: SimView) -> None:
        """Called after the world and the robot were (re)built, before the first read."""
        ...

    def read(self, sim: SimView, frame: SensorFrame) -> SensorReadings:
        """Readings for the frame just measured (``frame`` holds the built-in sensors)."""
        ...
