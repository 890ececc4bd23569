"""Runs robot-core with the simulator in-process, as fast as the machine allows, and records it.

A scenario is robot + world + task (dm_control's split): the harness builds the robot and
its world from a scene name, the task script drives it tick by tick through the same
commands the bus would carry, and the recorder keeps what the score needs.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot_core.config import RobotConfig
from robot_core.hardware import create_hardware
from robot_core.messages import RobotState, TeleopCommand
from robot_core.runtime.core import RobotCore
from sim.scenes import Scene


@dataclass
class Recorder:
    """Per-tick samples of a run."""

    t_s: list[float] = field(default_factory=list)
    truth_xyz: list[tuple[float, float, float]] = field(default_factory=list)
    truth_rpy: list[tuple[float, float, float]] = field(default_factory=list)
    odom_xy_yaw: list[tuple[float, float, float]] = field(default_factory=list)
    collisions: set[str] = field(default_factory=set)
    fallen: bool = False

    def add(self, state: RobotState) -> None:
        self.t_s.append(state.stamp_s)
        truth = state.pose_truth
        if truth is not None:
            self.truth_xyz.append((truth.x_m, truth.y_m, truth.z_m))
            self.truth_rpy.append((truth.roll_rad, truth.pitch_rad, truth.yaw_rad))
        o = state.pose_odom
        self.odom_xy_yaw.append((o.x_m, o.y_m, o.yaw_rad))
        self.collisions.update(state.collisions)
        self.fallen = self.fallen or state.fallen

    def max_tilt_deg(self, skip: int = 0) -> float:
        rpy = np.array(self.truth_rpy[skip:])
        if rpy.size == 0:
            return math.nan
        tilt = np.degrees(np.arccos(np.clip(np.cos(rpy[:, 0]) * np.cos(rpy[:, 1]), -1.0, 1.0)))
        return float(tilt.max())


@contextmanager
def simulated_robot(
    scene: str | Scene = "empty",
    seed: int = 0,
    config: RobotConfig | None = None,
    camera: bool = False,
    **options: Any,
) -> Iterator[RobotCore]:
    """A reset RobotCore on the PyBullet backend, closed afterwards. The depth camera (and so
    the world model) is on only when asked for: rendering costs ≈ 20 ms a frame."""
    config = config or RobotConfig()
    hardware = create_hardware("sim", config, scene=scene, camera=camera, **options)
    core = RobotCore(config, hardware)
    try:
        core.reset(seed=seed)
        yield core
    finally:
        core.close()


class Driver:
    """Sends teleop the way the console does: a fresh command every tick, numbered."""

    def __init__(self, core: RobotCore, recorder: Recorder) -> None:
        self.core = core
        self.recorder = recorder
        self.seq = 0

    def drive(
        self, forward: float = 0.0, sideways: float = 0.0, yaw_rate: float = 0.0
    ) -> RobotState:
        self.seq += 1
        self.core.submit(
            TeleopCommand(
                forward_m_s=forward,
                sideways_m_s=sideways,
                yaw_rate_rad_s=yaw_rate,
                ttl_s=0.3,
                seq=self.seq,
                source="scenario",
                stamp_s=self.core.now_s,
            )
        )
        return self.idle()

    def idle(self) -> RobotState:
        state = self.core.tick()
        self.recorder.add(state)
        return state

    def for_seconds(self, seconds: float, **twist: float) -> RobotState:
        """Hold a twist (zero when none is given, as a released stick sends) for ``seconds``."""
        ticks = round(seconds / self.core.config.gait.period_s)
        state = self.core.state
        for _ in range(ticks):
            state = self.drive(**twist)
        return state
