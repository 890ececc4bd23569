"""The ``sim`` hardware backend factory (entry point ``hexapod.hardware: sim``)."""

from __future__ import annotations

from collections.abc import Sequence

from robot_core.config import RobotConfig
from sim.hardware import SimHardware
from sim.scenes import Scene
from sim.sensors import SimSensor


def create_hardware(
    config: RobotConfig,
    scene: str | Scene = "empty",
    sensors: Sequence[SimSensor] = (),
    seed: int | None = None,
) -> SimHardware:
    """A :class:`SimHardware` for ``config`` in ``scene`` (a registered name or a Scene).

    ``sensors`` are extra sensor plug-ins (see :mod:`sim.sensors`); ``seed`` seeds the first
    reset (later resets take their own seed).
    """
    return SimHardware(config, scene=scene, sensors=sensors, seed=seed)
