"""Every installed-in-tree backend passes the one conformance checker."""

from __future__ import annotations

import numpy as np
import pytest

from robot_core.config import RobotConfig
from robot_core.errors import HardwareError
from robot_core.hardware import JointCommand, available_backends, create_hardware
from robot_core.hardware.fake import FakeHardware
from robot_core.kinematics import standing_joint_angles
from robot_core.perception import CameraConfig
from tests.hardware.conformance import CHECKS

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
        extras = hw.reset(standing_joint_angles(CONFIG), seed=0).extras
        assert {"fsr_voltage_v", "fsr_adc", "depth_m", "depth_stamp_s"} <= set(extras)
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
