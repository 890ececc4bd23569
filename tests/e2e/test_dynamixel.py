"""`hexapod core --hardware dynamixel` as a real process on an emulated servo bus, with the
console server: it comes online, walks, names an injected servo fault, and drops the torque
when it exits."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from hexapod.client import Console
from hexapod.drivers.dynamixel.calibration import stock_calibration
from hexapod.drivers.emulator import phantomx_bus
from robot_core.config import RobotConfig
from tests.processes import Stack, spawn, wait_for

pytestmark = pytest.mark.processes


def test_core_drives_the_emulated_robot_through_the_console(log_dir: Path, tmp_path: Path) -> None:
    config = RobotConfig()
    with phantomx_bus(stock_calibration(config.leg)) as bus:
        robot_toml = tmp_path / "robot.toml"
        robot_toml.write_text(f'[dynamixel]\nport = "{bus.port_path}"\npacket_timeout_ms = 50.0\n')
        stack = Stack.make(log_dir, hardware="dynamixel")
        stack.core = spawn(
            "core",
            ["-m", "hexapod.cli", "core", "--hardware", "dynamixel", "--config", str(robot_toml),
             "--listen", stack.endpoint],
            log_dir,
        )  # fmt: skip
        try:
            stack.start_server()
            stack.wait_online(timeout_s=30.0)
            with Console(stack.url) as console:
                robot = console.robot(stack.robot_id)
                assert robot.state().battery_v == pytest.approx(11.1)
                assert all(s.torque_enabled for s in bus.servos.values())
                robot.mode(1)
                robot.teleop(forward_m_s=0.1, for_s=2.0, ttl_s=0.4)
                assert robot.state().pose_odom.x_m >= 0.03
                with bus.lock:
                    bus.servo(16).set_temperature(80)
                fault = robot.wait_for(lambda s: bool(s.faults), 5.0, "the fault in the state")
            assert "servo 16 (RM_femur): overheating" in fault.faults
            assert fault.estop and "servo 16 (RM_femur)" in fault.mode_status
            assert stack.core.stop(signal.SIGTERM, timeout_s=5.0) == 0, stack.core.log()
            wait_for(
                lambda: not any(s.torque_enabled for s in bus.servos.values()), 2.0, "torque off"
            )
        except BaseException:
            print(stack.logs())
            raise
        finally:
            stack.stop()
