"""Every installed-in-tree backend passes the one conformance checker."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robot_core.config import RobotConfig
from robot_core.contact import fsr_voltages
from robot_core.errors import HardwareError
from robot_core.hardware import (
    DepthImage,
    JointCommand,
    SensorFrame,
    available_backends,
    create_hardware,
)
from robot_core.hardware.fake import FakeHardware
from robot_core.kinematics import standing_joint_angles
from robot_core.perception import CameraConfig
from robot_core.runtime.world_model import depth_of
from tests.hardware.conformance import CHECKS, check_sensor_contract

CONFIG = RobotConfig()
BACKENDS = ("fake", "sim")
OPTIONS: dict[str, dict[str, object]] = {
    "fake": {},
    # The sim with all its sensors; a small depth image keeps the checks fast.
    "sim": {"camera_config": CameraConfig(width_px=80, height_px=60)},
}


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
@pytest.mark.parametrize("backend", BACKENDS)
def test_conformance(backend: str, check) -> None:
    check(lambda: create_hardware(backend, CONFIG, **OPTIONS[backend]), CONFIG)


def test_sim_has_every_sensor() -> None:
    hw = create_hardware("sim", CONFIG, **OPTIONS["sim"])
    try:
        assert hw.info.has_depth_camera and hw.info.has_foot_sensors and hw.info.has_ground_truth
        assert hw.info.has_fsr
        frame = hw.reset(standing_joint_angles(CONFIG), seed=0)
        assert frame.depth is not None and frame.fsr_voltage_v is not None
        assert "fsr_adc" in frame.extras
    finally:
        hw.close()


def test_backends_are_installed() -> None:
    assert set(BACKENDS) <= set(available_backends())


def test_fake_loads_only_the_lowest_feet() -> None:
    fake = FakeHardware(CONFIG)
    q = standing_joint_angles(CONFIG)
    q[3 * 1 + 1] += 0.3  # RM femur up: that foot leaves the ground
    forces = fake.foot_forces_n(q)
    assert forces[1] == 0.0
    assert np.allclose(forces[[0, 2, 3, 4, 5]], CONFIG.mass.total_kg * 9.81 / 5)


def test_fake_joints_respect_servo_speed() -> None:
    fake = FakeHardware(CONFIG)
    q = standing_joint_angles(CONFIG)
    fake.reset(q)
    target = q.copy()
    target[0] += 1.0
    frame = fake.step(JointCommand(0.0, target))
    assert frame.joint_velocities_rad_s[0] == pytest.approx(CONFIG.servo.no_load_speed_rad_s)


def test_fake_refuses_options() -> None:
    with pytest.raises(HardwareError):
        create_hardware("fake", CONFIG, scene="room")


class _FakeWithCamera:
    """The fake backend plus a flat depth image every 4th tick and six FSR voltages, put where
    ``where`` says: ``"contract"`` (the typed fields), ``"extras-depth"`` (the depth image in
    ``extras["depth_m"]``, the old contract's name) or ``"extras-fsr"`` (the FSR voltages in
    ``extras["fsr_voltage_v"]``)."""

    def __init__(self, where: str) -> None:
        self._fake = FakeHardware(CONFIG)
        self._where = where
        self.info = dataclasses.replace(self._fake.info, has_depth_camera=True, has_fsr=True)

    def _dress(self, frame: SensorFrame) -> SensorFrame:
        ticks = round(frame.stamp_s / CONFIG.gait.period_s)
        depth = None
        if ticks % 4 == 0:
            depth = DepthImage(frame.stamp_s, np.full((6, 8), 1.5, dtype=np.float32))
        volts = np.where(frame.foot_force_n > 0.5, 0.9, 0.0)
        extras: dict[str, object] = {}
        if self._where == "extras-depth" and depth is not None:
            extras["depth_m"], depth = depth.depth_m, None
        if self._where == "extras-fsr":
            extras["fsr_voltage_v"], volts = volts, None
        return dataclasses.replace(frame, depth=depth, fsr_voltage_v=volts, extras=extras)

    def reset(self, joint_positions_rad, seed=None) -> SensorFrame:
        return self._dress(self._fake.reset(joint_positions_rad, seed))

    def step(self, command: JointCommand) -> SensorFrame:
        return self._dress(self._fake.step(command))

    def close(self) -> None:
        self._fake.close()


def test_conformance_passes_a_backend_with_readings_in_the_contract_fields() -> None:
    check_sensor_contract(lambda: _FakeWithCamera("contract"), CONFIG)


@pytest.mark.parametrize("where", ["extras-depth", "extras-fsr"])
def test_conformance_fails_a_backend_whose_readings_robot_core_would_not_find(where) -> None:
    """The bug of issue 12: depth published as ``depth_m`` while robot-core reads another name
    gave an empty map on a driver that passed conformance. Now it cannot pass."""
    hw = _FakeWithCamera(where)
    frame = hw.reset(standing_joint_angles(CONFIG))
    reader = depth_of if where == "extras-depth" else fsr_voltages
    assert reader(frame) is None  # robot-core indeed sees nothing
    with pytest.raises(AssertionError, match=r"without fsr_voltage_v|no SensorFrame\.depth"):
        check_sensor_contract(lambda: _FakeWithCamera(where), CONFIG)
