"""An MPU-6050-class IMU over I²C (smbus2): gyro in rad/s, accelerometer in m/s², body frame.

The part gives rates and specific force, not an orientation (robot-core estimates its
attitude itself, :mod:`robot_core.estimation.attitude`). The mounting is assumed
axis-aligned with the body frame (x forward, y left, z up); ``gyro_bias_rad_s`` is
subtracted (measure it at rest).
"""

from __future__ import annotations

import math
from typing import Protocol

from robot_core.errors import HardwareError
from robot_core.hardware import ImuReading

GRAVITY_M_S2 = 9.80665
PWR_MGMT_1 = 0x6B
WHO_AM_I = 0x75
ACCEL_XOUT_H = 0x3B
GYRO_CONFIG = 0x1B
ACCEL_CONFIG = 0x1C
ACCEL_LSB_PER_G = 16384.0
"""±2 g full scale."""
GYRO_LSB_PER_DEG_S = 131.0
"""±250 °/s full scale."""
KNOWN_WHO_AM_I = (0x68, 0x70, 0x71, 0x73)
"""MPU-6050, MPU-6500, MPU-9250, MPU-9255."""


class I2cBus(Protocol):
    """The part of ``smbus2.SMBus`` this reader uses (a fake in tests)."""

    def read_byte_data(self, i2c_addr: int, register: int) -> int: ...

    def write_byte_data(self, i2c_addr: int, register: int, value: int) -> None: ...

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]: ...


def _s16(hi: int, lo: int) -> int:
    v = hi << 8 | lo
    return v - 0x10000 if v & 0x8000 else v


class Mpu6050:
    def __init__(
        self,
        bus: I2cBus,
        address: int = 0x68,
        gyro_bias_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        self.bus = bus
        self.address = address
        self.gyro_bias_rad_s = gyro_bias_rad_s
        try:
            who = bus.read_byte_data(address, WHO_AM_I)
            bus.write_byte_data(address, PWR_MGMT_1, 0x00)  # wake up, internal clock
            bus.write_byte_data(address, GYRO_CONFIG, 0x00)
            bus.write_byte_data(address, ACCEL_CONFIG, 0x00)
        except OSError as exc:
            raise HardwareError(f"no IMU answers at I²C address {address:#04x}: {exc}") from exc
        if who not in KNOWN_WHO_AM_I:
            raise HardwareError(
                f"the part at {address:#04x} is not an MPU-6050 (WHO_AM_I {who:#04x})"
            )

    @staticmethod
    def open(bus_number: int, address: int = 0x68) -> Mpu6050:
        """The IMU on ``/dev/i2c-<bus_number>`` (needs the ``robot`` extra: smbus2)."""
        try:
            from smbus2 import SMBus
        except ImportError as exc:
            raise HardwareError(
                "the IMU needs smbus2: pip install 'hexapod-console[robot]'"
            ) from exc
        try:
            return Mpu6050(SMBus(bus_number), address)
        except OSError as exc:
            raise HardwareError(f"cannot open /dev/i2c-{bus_number}: {exc}") from exc

    def read(self) -> ImuReading:
        try:
            raw = self.bus.read_i2c_block_data(self.address, ACCEL_XOUT_H, 14)
        except OSError as exc:
            raise HardwareError(f"IMU read failed: {exc}") from exc
        a = [_s16(raw[i], raw[i + 1]) / ACCEL_LSB_PER_G * GRAVITY_M_S2 for i in (0, 2, 4)]
        g = [
            math.radians(_s16(raw[i], raw[i + 1]) / GYRO_LSB_PER_DEG_S) - b
            for i, b in zip((8, 10, 12), self.gyro_bias_rad_s, strict=True)
        ]
        return ImuReading(
            angular_velocity_rad_s=(g[0], g[1], g[2]),
            linear_acceleration_m_s2=(a[0], a[1], a[2]),
        )
