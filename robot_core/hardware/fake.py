"""``FakeHardware``: an in-memory robot for tests and for running robot-core without PyBullet.

Model (deliberately simple, deterministic, no physics):

- joints follow their targets with a first-order lag of time constant ``JOINT_TIME_CONSTANT_S``,
  never faster than the servo's no-load speed; joint rates are the finite differences;
- the body never moves: the IMU reads level and still (zero rate, specific force (0, 0, +g)
  in the body frame);
- no FSRs and no camera (``fsr_voltage_v`` and ``depth`` stay ``None``);
- the weight ``m·g`` is shared equally among the feet whose FK height (body frame) lies within
  ``CONTACT_BAND_M`` of the lowest foot;
- there is no ground truth (``info.has_ground_truth`` is False).

Time: ``stamp_s`` is ``steps × 1/config.gait.rate_hz`` since the last reset.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robot_core.config import RobotConfig
from robot_core.errors import HardwareError
from robot_core.hardware.commands import checked_positions
from robot_core.hardware.interface import (
    FloatArray,
    HardwareInfo,
    ImuReading,
    JointCommand,
    SensorFrame,
)
from robot_core.kinematics import BodyKinematics, standing_joint_angles
from robot_core.model import N_LEGS

GRAVITY_M_S2 = 9.81
JOINT_TIME_CONSTANT_S = 0.02
"""Time constant (s) of the joints' first-order response to a new target."""
CONTACT_BAND_M = 0.005
"""Feet within this height (m) of the lowest foot carry the weight."""

_LEVEL = ImuReading(
    angular_velocity_rad_s=(0.0, 0.0, 0.0),
    linear_acceleration_m_s2=(0.0, 0.0, GRAVITY_M_S2),
)


class FakeHardware:
    """Joints that obey, a body that stays level, feet that carry the weight evenly."""

    def __init__(self, config: RobotConfig) -> None:
        self.config = config
        self.period_s = config.gait.period_s
        self._kinematics = BodyKinematics(config)
        self._alpha = 1.0 - math.exp(-self.period_s / JOINT_TIME_CONSTANT_S)
        self._max_step_rad = config.servo.no_load_speed_rad_s * self.period_s
        self._info = HardwareInfo(
            name="fake", control_period_s=self.period_s, has_ground_truth=False
        )
        self._closed = False
        self._q = standing_joint_angles(config)
        self._dq = np.zeros_like(self._q)
        self._target = self._q.copy()
        self._steps = 0

    @property
    def info(self) -> HardwareInfo:
        return self._info

    def reset(self, joint_positions_rad: FloatArray, seed: int | None = None) -> SensorFrame:
        """Jump to ``joint_positions_rad`` at rest; ``seed`` is accepted (nothing is random)."""
        self._check_open()
        self._q = checked_positions(self.config.leg, joint_positions_rad)
        self._dq = np.zeros_like(self._q)
        self._target = self._q.copy()
        self._steps = 0
        return self._read()

    def step(self, command: JointCommand) -> SensorFrame:
        """Move the joints one control period towards ``command`` and read the sensors."""
        self._check_open()
        self._target = checked_positions(self.config.leg, command.positions_rad)
        move = np.clip(
            (self._target - self._q) * self._alpha, -self._max_step_rad, self._max_step_rad
        )
        self._q = self._q + move
        self._dq = move / self.period_s
        self._steps += 1
        return self._read()

    def close(self) -> None:
        """Nothing to release; later calls to ``reset``/``step`` raise."""
        self._closed = True

    def foot_forces_n(self, q_rad: FloatArray) -> FloatArray:
        """The weight (N) shared among the lowest feet of pose ``q_rad``, in leg order."""
        z = self._kinematics.fk(q_rad)[:, 2]
        loaded = z <= z.min() + CONTACT_BAND_M
        forces = np.zeros(N_LEGS)
        forces[loaded] = self.config.mass.total_kg * GRAVITY_M_S2 / int(loaded.sum())
        return forces

    def _check_open(self) -> None:
        if self._closed:
            raise HardwareError("the fake hardware is closed")

    def _read(self) -> SensorFrame:
        return SensorFrame(
            stamp_s=self._steps * self.period_s,
            joint_positions_rad=self._q.copy(),
            joint_velocities_rad_s=self._dq.copy(),
            imu=_LEVEL,
            foot_force_n=self.foot_forces_n(self._q),
        )


def create_hardware(config: RobotConfig, **options: Any) -> FakeHardware:
    """The ``fake`` backend (entry point ``hexapod.hardware: fake``); takes no options."""
    if options:
        raise HardwareError(f"the fake backend takes no options, got {', '.join(sorted(options))}")
    return FakeHardware(config)
