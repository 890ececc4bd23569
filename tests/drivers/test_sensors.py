"""Foot sensors on fake IIO files, the MPU-6050 on a fake I²C bus, the OpenNI2 camera's
missing-library message; and the backend with FSRs passes the conformance checker."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from hexapod.drivers.depth_openni import OpenNiDepthCamera, depth_m_from_mm
from hexapod.drivers.foot_sensors import IioFootSensors, force_from_voltage
from hexapod.drivers.imu import ACCEL_XOUT_H, GRAVITY_M_S2, WHO_AM_I, Mpu6050
from robot_core.config import FsrConfig
from robot_core.errors import HardwareError
from robot_core.kinematics import standing_joint_angles
from tests.drivers.conftest import CONFIG, Rig
from tests.hardware.conformance import CHECKS

FSR = FsrConfig()


def fsr_volts(force_n: float) -> float:
    """The divider voltage of the FSR power law (the sim's model, written out here)."""
    r = FSR.curve_r_at_1n_ohm * force_n ** (-FSR.curve_exponent)
    return FSR.supply_v * FSR.divider_ohm / (FSR.divider_ohm + r)


def iio_dir(tmp_path: Path, counts: dict[int, int]) -> Path:
    for channel, value in counts.items():
        (tmp_path / f"in_voltage{channel}_raw").write_text(f"{value}\n")
    return tmp_path


@pytest.mark.parametrize("force_n", [0.5, 2.0, 5.0, 12.0])
def test_force_from_voltage_inverts_the_fsr_law(force_n: float) -> None:
    assert force_from_voltage(FSR, fsr_volts(force_n)) == pytest.approx(force_n, rel=1e-6)


def test_no_force_below_the_contact_threshold() -> None:
    assert force_from_voltage(FSR, 0.05) == 0.0
    assert force_from_voltage(FSR, float("nan")) == 0.0


def test_iio_reader_scales_12_bits_over_1v8(tmp_path: Path) -> None:
    counts = round(fsr_volts(3.0) / 1.8 * 4095)
    device = iio_dir(tmp_path, {0: counts, 1: 0, 4: 4095})
    feet = IioFootSensors(FSR, (0, 1, None, 4, None, None), device)
    reading = feet.read()
    assert reading.voltage_v[0] == pytest.approx(counts / 4095 * 1.8)
    assert reading.force_n[0] == pytest.approx(3.0, rel=0.01)
    assert reading.force_n[1] == 0.0 and reading.voltage_v[3] == pytest.approx(1.8)
    assert np.isnan(reading.voltage_v[[2, 4, 5]]).all()


def test_iio_reader_names_a_missing_channel(tmp_path: Path) -> None:
    with pytest.raises(HardwareError, match=r"RM: .*in_voltage5_raw does not exist"):
        IioFootSensors(FSR, (0, 5, None, None, None, None), iio_dir(tmp_path, {0: 1}))


class FakeI2c:
    def __init__(self, who: int = 0x68, raw: list[int] | None = None) -> None:
        self.who = who
        self.raw = raw or [0] * 14
        self.writes: list[tuple[int, int, int]] = []

    def read_byte_data(self, addr: int, reg: int) -> int:
        assert reg == WHO_AM_I
        return self.who

    def write_byte_data(self, addr: int, reg: int, value: int) -> None:
        self.writes.append((addr, reg, value))

    def read_i2c_block_data(self, addr: int, reg: int, length: int) -> list[int]:
        assert (reg, length) == (ACCEL_XOUT_H, 14)
        return self.raw


def _be16(v: int) -> list[int]:
    v &= 0xFFFF
    return [v >> 8, v & 0xFF]


def test_mpu6050_scales_gyro_and_accelerometer() -> None:
    raw = _be16(0) + _be16(-8192) + _be16(16384) + _be16(0) + _be16(131) + _be16(-262) + _be16(0)
    imu = Mpu6050(FakeI2c(raw=raw))
    reading = imu.read()
    ax, ay, az = reading.linear_acceleration_m_s2
    assert (ax, ay, az) == pytest.approx((0.0, -0.5 * GRAVITY_M_S2, GRAVITY_M_S2))
    assert reading.angular_velocity_rad_s == pytest.approx((math.radians(1), math.radians(-2), 0))
    assert (0x68, 0x6B, 0) in imu.bus.writes  # woken up


def test_mpu6050_refuses_another_part() -> None:
    with pytest.raises(HardwareError, match="not an MPU-6050"):
        Mpu6050(FakeI2c(who=0x12))


def test_openni_missing_library_says_how_to_fix(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "openni", None)
    with pytest.raises(HardwareError, match="pip install openni"):
        OpenNiDepthCamera()


def test_depth_frame_conversion() -> None:
    mm = np.arange(320 * 240, dtype=np.uint16) % 4000
    depth = depth_m_from_mm(mm.tobytes(), 320, 240)
    assert depth.shape == (240, 320) and depth.dtype == np.float32
    assert depth[0, 1] == pytest.approx(0.001)
    with pytest.raises(HardwareError, match="pixels"):
        depth_m_from_mm(mm[:100].tobytes(), 320, 240)


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
def test_backend_with_foot_sensors_passes_conformance(rig: Rig, tmp_path: Path, check) -> None:
    """Each foot's FSR reads the standing share of the weight through fake IIO files."""
    share_n = CONFIG.mass.total_kg * 9.81 / 6
    device = iio_dir(tmp_path, dict.fromkeys(range(6), round(fsr_volts(share_n) / 1.8 * 4095)))
    config = dataclasses.replace(
        CONFIG,
        dynamixel=dataclasses.replace(
            CONFIG.dynamixel, fsr_adc_channels=(0, 1, 2, 3, 4, 5), iio_device=str(device)
        ),
    )
    check(lambda: rig.backend(rig.bus(), config), config)


def test_backend_reports_the_fsrs(rig: Rig, tmp_path: Path) -> None:
    device = iio_dir(tmp_path, {2: 1000, 5: 10})
    config = dataclasses.replace(
        CONFIG,
        dynamixel=dataclasses.replace(
            CONFIG.dynamixel, fsr_adc_channels=(-1, -1, 2, -1, -1, 5), iio_device=str(device)
        ),
    )
    hw = rig.backend(rig.bus(), config)
    assert hw.info.has_fsr and hw.info.has_foot_sensors
    frame = hw.reset(standing_joint_angles(config))
    assert frame.fsr_voltage_v is not None
    assert frame.fsr_voltage_v[2] == pytest.approx(1000 / 4095 * 1.8)
    assert frame.foot_force_n[2] > 0 and frame.foot_force_n[5] == 0.0
    assert np.isnan(frame.fsr_voltage_v[0]) and frame.extras["fsr_adc"][2] == 1000
