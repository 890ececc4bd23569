"""Fixtures: the real dynamixel backend driven through the SDK against emulated AX-12 buses."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator

import numpy as np
import pytest

from hexapod.drivers.dynamixel.backend import DynamixelHardware
from hexapod.drivers.dynamixel.calibration import Calibration, stock_calibration
from hexapod.drivers.emulator import PtyBus, phantomx_bus
from robot_core.config import RobotConfig
from robot_core.hardware import create_hardware
from robot_core.kinematics import standing_joint_angles

# A generous reply timeout: the emulator shares two busy cores with the whole test run.
CONFIG = dataclasses.replace(
    RobotConfig(), dynamixel=dataclasses.replace(RobotConfig().dynamixel, packet_timeout_ms=100.0)
)
CALIBRATION = stock_calibration(CONFIG.leg)


def no_sleep(_: float) -> None:
    return None


class Rig:
    """Emulated buses and the backends on them; everything is closed at teardown."""

    def __init__(self) -> None:
        self.buses: list[PtyBus] = []
        self.hardware: list[DynamixelHardware] = []

    def bus(self, q_rad: np.ndarray | None = None, **kw: object) -> PtyBus:
        bus = phantomx_bus(CALIBRATION, q_rad, **kw)  # type: ignore[arg-type]
        self.buses.append(bus)
        return bus

    def bus_of(self, calibration: Calibration, q_rad: np.ndarray | None = None) -> PtyBus:
        bus = phantomx_bus(calibration, q_rad)
        self.buses.append(bus)
        return bus

    def backend(self, bus: PtyBus, config: RobotConfig = CONFIG) -> DynamixelHardware:
        hw = create_hardware("dynamixel", config, port=bus.port_path, sleep=no_sleep)
        assert isinstance(hw, DynamixelHardware)
        self.hardware.append(hw)
        return hw

    def factory(self, q_rad: np.ndarray | None = None) -> Callable[[], DynamixelHardware]:
        return lambda: self.backend(self.bus(q_rad))

    def close(self) -> None:
        for hw in self.hardware:
            hw.close()
        for bus in self.buses:
            bus.close()


@pytest.fixture
def rig() -> Iterator[Rig]:
    r = Rig()
    yield r
    r.close()


@pytest.fixture
def standing() -> np.ndarray:
    return standing_joint_angles(CONFIG)
