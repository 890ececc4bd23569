"""Runs robot-core with the simulator in-process, as fast as the machine allows, and records it.

A scenario is robot + world + task (dm_control's split): the harness builds the robot and
its world from a scene name, the task script drives it tick by tick through the same
commands the bus would carry, and the recorder keeps what the score needs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from hexapod.scenarios.registry import ScenarioOptions
from hexapod.sim.scenes import Scene
from robot_core.config import RobotConfig, with_ideal_sensors
from robot_core.hardware import create_hardware
from robot_core.messages import RobotState, TeleopCommand
from robot_core.rotations import tilt_rad
from robot_core.runtime.core import RobotCore


@dataclass
class Recorder:
    """Per-tick samples of a run."""

    t_s: list[float] = field(default_factory=list)
    truth_xyz: list[tuple[float, float, float]] = field(default_factory=list)
    truth_rpy: list[tuple[float, float, float]] = field(default_factory=list)
    odom_xy_yaw: list[tuple[float, float, float]] = field(default_factory=list)
    translating: list[bool] = field(default_factory=list)
    """Whether the gait was commanded to translate (not only to turn, or to stand)."""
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
        c = state.command
        self.translating.append(max(abs(c.forward_m_s), abs(c.sideways_m_s)) > 1e-3)
        self.collisions.update(state.collisions)
        self.fallen = self.fallen or state.fallen

    def tilt_deg(self, skip: int = 0) -> npt.NDArray[np.float64]:
        """True body tilt (°) of every sample from ``skip`` on."""
        rpy = np.array(self.truth_rpy[skip:]).reshape(-1, 3)
        return np.degrees(tilt_rad(rpy[:, 0], rpy[:, 1]))

    def max_tilt_deg(self, skip: int = 0) -> float:
        tilt = self.tilt_deg(skip)
        return float(tilt.max()) if tilt.size else math.nan


#: Called with every RobotCore :func:`simulated_robot` builds, once it is reset (for example
#: ``hexapod scenario --record`` attaching its recorder).
CORE_OBSERVERS: list[Callable[[RobotCore], None]] = []


def base_config(options: ScenarioOptions) -> RobotConfig:
    """The robot configuration every scenario starts from (controls derive theirs from it):
    the default robot, with exact sensors when ``options.ideal_sensors``."""
    config = RobotConfig()
    return with_ideal_sensors(config) if options.ideal_sensors else config


@contextmanager
def simulated_robot(
    scene: str | Scene = "empty",
    seed: int = 0,
    config: RobotConfig | None = None,
    camera: bool = False,
    ideal_sensors: bool = False,
    **options: Any,
) -> Iterator[RobotCore]:
    """A reset RobotCore on the PyBullet backend, closed afterwards. The depth camera (and so
    the world model) is on only when asked for: rendering costs ≈ 20 ms a frame. The sensors
    are imperfect (``config.sim.noise``) unless ``ideal_sensors`` (or the config says so)."""
    config = config or RobotConfig()
    if ideal_sensors:
        config = with_ideal_sensors(config)
    hardware = create_hardware("sim", config, scene=scene, camera=camera, **options)
    core = RobotCore(config, hardware)
    try:
        core.reset(seed=seed)
        for observe in CORE_OBSERVERS:
            observe(core)
        yield core
    finally:
        core.close()


class Driver:
    """Sends teleop the way the console does: a fresh command every tick, numbered."""

    def __init__(
        self,
        core: RobotCore,
        recorder: Recorder,
        on_tick: Callable[[RobotCore], None] | None = None,
    ) -> None:
        self.core = core
        self.recorder = recorder
        self.seq = 0
        self.on_tick = on_tick
        """Called after every tick (e.g. to note the true camera pose of a depth frame)."""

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
        if self.on_tick is not None:
            self.on_tick(self.core)
        return state

    def for_seconds(self, seconds: float, **twist: float) -> RobotState:
        """Hold a twist (zero when none is given, as a released stick sends) for ``seconds``."""
        ticks = round(seconds / self.core.config.gait.period_s)
        state = self.core.state
        for _ in range(ticks):
            state = self.drive(**twist)
        return state

    def turn_by(
        self,
        angle_rad: float,
        max_rate_rad_s: float,
        decel_rad_s2: float,
        tolerance_rad: float,
        timeout_s: float,
    ) -> int:
        """Turn in place by ``angle_rad`` on odometry, at up to ``max_rate_rad_s`` and easing
        off so that ``decel_rad_s2`` still stops it in time (v² = 2 a d); returns the ticks."""
        turned = 0.0
        last = self.core.state.pose_odom.yaw_rad
        ticks = 0
        for ticks in range(round(timeout_s / self.core.config.gait.period_s)):  # noqa: B007
            err = angle_rad - turned
            if abs(err) <= tolerance_rad:
                break
            rate = min(max_rate_rad_s, math.sqrt(2.0 * decel_rad_s2 * abs(err)))
            self.drive(yaw_rate=math.copysign(rate, err))
            yaw = self.core.state.pose_odom.yaw_rad
            turned += math.remainder(yaw - last, 2 * math.pi)
            last = yaw
        return ticks
