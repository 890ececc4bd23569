"""``DynamixelHardware``: the real PhantomX behind the ``Hardware`` protocol (issue 17).

Per tick (:meth:`step`): one SYNC WRITE of goal position and moving speed for all 18 servos,
then ``reads_per_tick`` telemetry reads (position, speed, load, voltage, temperature) in a
round robin, failing servos first; the frame carries the newest reading of every servo, the
latched servo faults and the battery voltage (median of the servos' supply readings).

- Start: every servo is pinged (a missing one is a :class:`HardwareError` naming its ID),
  its return delay set, its torque switched on. :meth:`reset` moves to the first pose
  slowly (``start_speed_rad_s``), re-sending the goal each period until every servo is
  within ``start_tolerance_rad`` and has stopped moving; stamps restart at 0.
- Exit: :meth:`close` switches the torque off (one broadcast write) and closes the port.
- :meth:`set_torque` lets robot-core switch it off on a latched e-stop (policy
  ``safety.torque_off_on_estop``).
- Without foot sensors the foot forces are a model estimate: the weight shared by the
  lowest feet of the measured pose (like the fake); without an IMU the IMU reads level.
"""

from __future__ import annotations

import logging
import statistics
import time
from collections.abc import Callable
from functools import partial
from typing import Any, Protocol

import numpy as np

from hexapod.drivers.dynamixel.bus import Reply, ServoBus
from hexapod.drivers.dynamixel.calibration import Calibration, load_calibration
from hexapod.drivers.dynamixel.control_table import (
    AX12_MODEL_NUMBER,
    TELEMETRY_LENGTH,
    TELEMETRY_START,
    Address,
)
from hexapod.drivers.dynamixel.faults import FaultTracker
from hexapod.drivers.dynamixel.schedule import RoundRobin
from hexapod.drivers.dynamixel.units import RAD_S_PER_SPEED_UNIT, Telemetry, speed_units
from hexapod.drivers.foot_sensors import IioFootSensors
from hexapod.drivers.imu import GRAVITY_M_S2, Mpu6050
from robot_core.config import RobotConfig
from robot_core.errors import HardwareError
from robot_core.hardware import (
    DepthImage,
    HardwareHealth,
    HardwareInfo,
    ImuReading,
    JointCommand,
    SensorFrame,
)
from robot_core.hardware.commands import checked_positions
from robot_core.hardware.interface import FloatArray
from robot_core.kinematics import BodyKinematics
from robot_core.model import JOINT_NAMES, N_JOINTS, N_LEGS

log = logging.getLogger(__name__)

FSR_ADC_KEY = "fsr_adc"
"""Extras key of the raw ADC counts (robot-core reads the typed ``fsr_voltage_v``)."""
CONTACT_BAND_M = 0.005
START_PING_TRIES = 3
"""A servo is missing at start when this many pings in a row go unanswered."""
SPEED_MARGIN = 1.5
"""Moving speed = this × the goal's change per period, so a servo keeps up with its goal."""


class DepthSource(Protocol):
    """A depth camera thread (:class:`drivers.depth_openni.OpenNiDepthCamera`)."""

    def latest(self) -> tuple[np.ndarray, float] | None:
        """(depth in metres, capture time on ``time.monotonic``), or None yet."""
        ...

    def close(self) -> None: ...


_LEVEL = ImuReading((0.0, 0.0, 0.0), (0.0, 0.0, GRAVITY_M_S2))


class DynamixelHardware:
    def __init__(
        self,
        config: RobotConfig,
        bus: ServoBus,
        calibration: Calibration,
        foot_sensors: IioFootSensors | None = None,
        imu: Mpu6050 | None = None,
        sleep: Callable[[float], None] = time.sleep,
        camera: DepthSource | None = None,
    ) -> None:
        self.config = config
        self.bus = bus
        self.calibration = calibration
        self.foot_sensors = foot_sensors
        self.imu = imu
        self.camera = camera
        self._last_depth_capture: float | None = None
        self._sleep = sleep
        self._dxl = config.dynamixel
        self.period_s = config.gait.period_s
        self._info = HardwareInfo(
            is_real=True,
            name="dynamixel",
            control_period_s=self.period_s,
            has_ground_truth=False,
            has_depth_camera=camera is not None,
            has_foot_sensors=foot_sensors is not None,
            has_fsr=foot_sensors is not None,
            joints_read_every_tick=self._dxl.reads_per_tick >= N_JOINTS,
        )
        self._kinematics = BodyKinematics(config)
        ids = calibration.ids
        self.faults = FaultTracker(ids, self._dxl.max_comm_failures)
        self.schedule = RoundRobin(N_JOINTS, self._dxl.reads_per_tick)
        self._telemetry: list[Telemetry | None] = [None] * N_JOINTS
        self._goal_rad = np.zeros(N_JOINTS)
        self._steps = 0
        self._closed = False
        self._start()

    # --- start and stop -----------------------------------------------------------------

    def _start(self) -> None:
        missing, wrong = [], []
        for joint, servo_id in enumerate(self.calibration.ids):
            for _ in range(START_PING_TRIES):
                reply, model = self.bus.ping(servo_id)
                if reply.ok:
                    break
            if not reply.ok:
                missing.append(f"{servo_id} ({JOINT_NAMES[joint]})")
            elif model != AX12_MODEL_NUMBER:
                wrong.append(f"{servo_id} (model {model})")
        if missing or wrong:
            self.bus.close()
            text = []
            if missing:
                text.append(f"servo(s) missing on {self.bus.port_name}: {', '.join(missing)}")
            if wrong:
                text.append(f"not AX-12A: {', '.join(wrong)}")
            raise HardwareError(
                "; ".join(text)
                + " — run `hexapod servos scan` (a browned-out servo answers on ID 1)"
            )
        delay = self._dxl.return_delay_us // 2
        for servo_id in self.calibration.ids:
            current = self._must(
                partial(self.bus.read, servo_id, Address.RETURN_DELAY, 1),
                servo_id,
                "read the return delay",
            )
            if current.data[0] != delay:  # EEPROM: write only when it differs
                self._must(
                    partial(self.bus.write1, servo_id, Address.RETURN_DELAY, delay),
                    servo_id,
                    "set the return delay",
                )
        self.set_torque(True)

    def _must(self, request: Callable[[], Reply], servo_id: int, what: str) -> Reply:
        """``request`` until it is answered, up to START_PING_TRIES times (a start-up packet
        lost on a busy bus is sent again, as the pings are); a servo that never answers is an
        error naming it."""
        for _ in range(START_PING_TRIES):
            reply = request()
            if reply.ok:
                return reply
        raise HardwareError(f"servo {servo_id}: could not {what} ({reply.comm.value})")

    def set_torque(self, enabled: bool) -> None:
        """Switch every servo's torque on (each write checked) or off (one broadcast)."""
        self._check_open()
        if not enabled:
            self.bus.broadcast1(Address.TORQUE_ENABLE, 0)
            return
        for servo_id in self.calibration.ids:
            self._must(
                partial(self.bus.write1, servo_id, Address.TORQUE_ENABLE, 1),
                servo_id,
                "enable torque",
            )

    def close(self) -> None:
        """Torque off, port closed; calling it twice is harmless."""
        if self._closed:
            return
        self._closed = True
        try:
            if self.bus.is_open:
                self.bus.broadcast1(Address.TORQUE_ENABLE, 0)
        finally:
            self.bus.close()
            if self.camera is not None:
                self.camera.close()

    def _check_open(self) -> None:
        if self._closed:
            raise HardwareError("the dynamixel backend is closed")

    @property
    def info(self) -> HardwareInfo:
        return self._info

    # --- reset and step -----------------------------------------------------------------

    def reset(self, joint_positions_rad: FloatArray, seed: int | None = None) -> SensorFrame:
        """Move slowly to ``joint_positions_rad`` and read every servo; ``seed`` is unused."""
        self._check_open()
        q = self._checked(joint_positions_rad)
        self.faults.clear()
        self._read_all()
        start = self._positions_rad()
        goal = self.calibration.to_ticks(q)
        distance = np.abs(q - start)
        duration = max(float(distance.max()) / self._dxl.start_speed_rad_s, self.period_s)
        speeds = [speed_units(d / duration) for d in distance]
        deadline = time.monotonic() + max(self._dxl.start_timeout_s, 2.0 * duration)
        polls = 0
        previous = None
        while True:
            self.bus.sync_write_goals(self._goals(goal, speeds))
            polls += 1
            self._read_all(position_only=True)
            now = self._positions_rad()
            error = np.abs(now - q)
            settled = previous is not None and np.array_equal(now, previous)
            if error.max() <= self._dxl.start_tolerance_rad and settled:
                break
            previous = now
            if time.monotonic() > deadline and polls * self.period_s > duration:
                late = [
                    JOINT_NAMES[j] for j in np.flatnonzero(error > self._dxl.start_tolerance_rad)
                ]
                raise HardwareError(f"servos did not reach the start pose: {', '.join(late)}")
            self._sleep(self.period_s)
        self._read_all()
        self._goal_rad = q
        self._steps = 0
        self.schedule.reset()
        return self._frame()

    def step(self, command: JointCommand) -> SensorFrame:
        """One SYNC WRITE of the targets, then this tick's round-robin reads."""
        self._check_open()
        q = self._checked(command.positions_rad)
        goal = self.calibration.to_ticks(q)
        speeds = [
            speed_units(max(self._dxl.min_speed_rad_s, SPEED_MARGIN * abs(d) / self.period_s))
            for d in q - self._goal_rad
        ]
        self.bus.sync_write_goals(self._goals(goal, speeds))
        self._goal_rad = q
        for joint in self.schedule.batch(self.faults.failing):
            self._read_one(joint)
        self._steps += 1
        return self._frame()

    def _checked(self, q_rad: FloatArray) -> FloatArray:
        q = checked_positions(self.config.leg, q_rad)
        self.calibration.check_limits(q)
        return q

    def _goals(self, ticks: Any, speeds: list[int]) -> list[tuple[int, int, int]]:
        return [
            (servo_id, int(t), s)
            for servo_id, t, s in zip(self.calibration.ids, ticks, speeds, strict=True)
        ]

    # --- reading ------------------------------------------------------------------------

    def _read_one(self, joint: int, position_only: bool = False) -> None:
        servo_id = self.calibration.ids[joint]
        length = 2 if position_only else TELEMETRY_LENGTH
        reply = self.bus.read(servo_id, TELEMETRY_START, length)
        if not self.faults.record(joint, reply) or len(reply.data) != length:
            return
        old = self._telemetry[joint]
        if position_only and old is not None:
            ticks = reply.data[0] | reply.data[1] << 8
            self._telemetry[joint] = Telemetry(
                ticks, 0, old.load_fraction, old.voltage_v, old.temperature_c
            )
        elif not position_only:
            self._telemetry[joint] = Telemetry.decode(reply.data)

    def _read_all(self, position_only: bool = False) -> None:
        for joint in range(N_JOINTS):
            self._read_one(joint, position_only and self._telemetry[joint] is not None)
        unread = [JOINT_NAMES[j] for j, t in enumerate(self._telemetry) if t is None]
        if unread:
            raise HardwareError(f"no reading from the servos of {', '.join(unread)}")

    def _positions_rad(self) -> FloatArray:
        return self.calibration.to_rad([t.position_ticks for t in self._telemetry if t is not None])

    def _frame(self) -> SensorFrame:
        telemetry = [t for t in self._telemetry if t is not None]
        q = self._positions_rad()
        signs = np.array([s.direction for s in self.calibration.servos])
        dq = signs * np.array([t.speed_units for t in telemetry]) * RAD_S_PER_SPEED_UNIT
        extras: dict[str, object] = {}
        volts = None
        if self.foot_sensors is not None:
            feet = self.foot_sensors.read()
            force, volts = feet.force_n, feet.voltage_v
            extras = {FSR_ADC_KEY: feet.counts}
        else:
            force = self._estimated_forces(q)
        stamp_s = self._steps * self.period_s
        return SensorFrame(
            stamp_s=stamp_s,
            joint_positions_rad=q,
            joint_velocities_rad_s=dq,
            imu=self.imu.read() if self.imu is not None else _LEVEL,
            foot_force_n=force,
            fsr_voltage_v=volts,
            depth=self._depth(stamp_s),
            extras=extras,
            health=HardwareHealth(
                faults=self.faults.faults,
                battery_v=statistics.median(t.voltage_v for t in telemetry),
            ),
        )

    def _depth(self, stamp_s: float) -> DepthImage | None:
        """A new camera frame, stamped in backend time (its age subtracted from now)."""
        latest = self.camera.latest() if self.camera is not None else None
        if latest is None or latest[1] == self._last_depth_capture:
            return None
        depth, captured = latest
        self._last_depth_capture = captured
        age_s = max(0.0, time.monotonic() - captured)
        return DepthImage(stamp_s=stamp_s - age_s, depth_m=depth)

    def _estimated_forces(self, q: FloatArray) -> FloatArray:
        z = self._kinematics.fk(q)[:, 2]
        loaded = z <= z.min() + CONTACT_BAND_M
        forces = np.zeros(N_LEGS)
        forces[loaded] = self.config.mass.total_kg * 9.81 / int(loaded.sum())
        return forces


def create_hardware(config: RobotConfig, **options: Any) -> DynamixelHardware:
    """The ``dynamixel`` backend (entry point ``hexapod.hardware: dynamixel``).

    Options: ``port`` (overrides ``dynamixel.port``, e.g. an emulator's pty), ``sleep``
    (the pause between polls of the start move; tests pass a no-op).
    """
    unknown = set(options) - {"port", "sleep"}
    if unknown:
        raise HardwareError(f"the dynamixel backend takes port and sleep, not {sorted(unknown)}")
    dxl = config.dynamixel
    calibration = load_calibration(dxl.calibration_path, config.leg)
    feet = None
    if dxl.fsr_adc_channels:
        channels = tuple(None if c < 0 else c for c in dxl.fsr_adc_channels)
        feet = IioFootSensors(config.fsr, channels, dxl.iio_device)
    imu = Mpu6050.open(dxl.imu_i2c_bus, dxl.imu_address) if dxl.imu_i2c_bus >= 0 else None
    camera = None
    if dxl.depth_camera:
        from hexapod.drivers.depth_openni import OpenNiDepthCamera

        camera = OpenNiDepthCamera()
    bus = ServoBus(str(options.get("port") or dxl.port), dxl.baud_bps, dxl.packet_timeout_ms)
    try:
        return DynamixelHardware(
            config, bus, calibration, feet, imu, options.get("sleep", time.sleep), camera
        )
    except BaseException:
        bus.close()
        if camera is not None:
            camera.close()
        raise
