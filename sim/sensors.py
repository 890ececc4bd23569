"""The seam for simulated sensors beyond the built-in joints, IMU and foot forces.

A sensor plug-in is handed to :class:`~sim.hardware.SimHardware`; after every reset and every
control step the simulator reads it, and whatever mapping it returns is merged into
:attr:`~robot_core.hardware.SensorFrame.extras` of that frame. A plug-in finds the robot and the
world through the simulator it is given (``sim.client_id``, ``sim.robot_id``, ``sim.world``,
``sim.rng`` for seeded noise, ``sim.robot.link_names`` for link indices). PyBullet body ids
change on every reset (the simulation is rebuilt), so a plug-in must look them up in
:meth:`SimSensor.reset`, not in its constructor.

Extras keys are the plug-in's contract with robot-core; name them with units like every other
field. :data:`DEPTH_KEY` and :data:`DEPTH_STAMP_KEY` are reserved for the depth camera.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from robot_core.hardware import SensorFrame

if TYPE_CHECKING:
    from sim.hardware import SimHardware

DEPTH_KEY = "depth_m"
"""Extras key of the depth image (H, W) in metres along the optical axis."""
DEPTH_STAMP_KEY = "depth_stamp_s"
"""Extras key of the capture time (s, backend time) of the depth image in the same frame."""
PLATFORM_RPY_KEY = "platform_rpy_rad"
"""Extras key the simulator fills in scenes with a platform: its true (roll, pitch, yaw) (rad)."""
JOINT_TORQUE_KEY = "joint_torque_nm"
"""Extras key the simulator itself fills: the motor torque of each joint (N·m, joint order)."""


@runtime_checkable
class SimSensor(Protocol):
    """A simulated sensor read once per control step."""

    @property
    def extras_keys(self) -> frozenset[str]:
        """The keys this sensor adds to ``SensorFrame.extras``."""
        ...

    def reset(self, sim: SimHardware) -> None:
        """Called after the world and the robot were (re)built, before the first read."""
        ...

    def read(self, sim: SimHardware, frame: SensorFrame) -> Mapping[str, object]:
        """Readings for the frame just measured (``frame`` holds the built-in sensors)."""
        ...
