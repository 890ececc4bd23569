"""Servo tools for assembly and bring-up (``hexapod servos …``); each takes an open bus.

- :func:`scan`: which IDs answer (and their model), compared with the calibration: missing
  joints, unexpected IDs, and a servo on the factory ID 1 named as a probable brown-out reset
  of a missing one (KurtE/Phantom_Phoenix#3).
- :func:`set_id`, :func:`center` (every servo to tick 512, slowly, for mounting horns),
  :func:`calibrate` (read the pose the robot is held in as each joint's zero), and
  :func:`monitor_rows` (position, load, voltage, temperature, errors per servo).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

from hexapod.drivers.dynamixel.bus import ServoBus
from hexapod.drivers.dynamixel.calibration import Calibration
from hexapod.drivers.dynamixel.control_table import (
    FACTORY_ID,
    MAX_ID,
    TELEMETRY_LENGTH,
    TELEMETRY_START,
    Address,
    faults_of,
)
from hexapod.drivers.dynamixel.units import CENTER_TICKS, RAD_PER_TICK, Telemetry, speed_units
from robot_core.errors import HardwareError
from robot_core.model import JOINT_NAMES

CENTER_SPEED_RAD_S = 0.5
TRIES = 3
"""Reads a tool tries before it reports a servo as not answering."""


@dataclass(frozen=True)
class ScanReport:
    port: str
    baud_bps: int
    found: dict[int, int]
    """ID → model number of every servo that answered."""
    missing: tuple[tuple[int, str], ...] = ()
    """(ID, joint) the calibration expects that did not answer."""
    unexpected: tuple[int, ...] = ()
    hints: tuple[str, ...] = field(default=())

    def lines(self) -> list[str]:
        out = [f"{self.port} at {self.baud_bps} bps: {len(self.found)} servo(s) answered"]
        for servo_id, model in sorted(self.found.items()):
            out.append(f"  ID {servo_id:3d}  model {model}")
        out += [f"  MISSING ID {i} ({joint})" for i, joint in self.missing]
        out += [f"  UNEXPECTED ID {i}" for i in self.unexpected]
        out += [f"  hint: {h}" for h in self.hints]
        return out


def scan(
    bus: ServoBus, calibration: Calibration, ids: Iterable[int] = range(MAX_ID + 1)
) -> ScanReport:
    found: dict[int, int] = {}
    for servo_id in ids:
        reply, model = bus.ping(servo_id)
        if reply.ok:
            found[servo_id] = model
    expected = dict(zip(calibration.ids, JOINT_NAMES, strict=True))
    missing = tuple((i, j) for i, j in expected.items() if i not in found)
    unexpected = tuple(i for i in sorted(found) if i not in expected)
    hints = []
    if missing and FACTORY_ID in found:
        names = ", ".join(f"{i} ({j})" for i, j in missing)
        own = (
            f" (ID 1 is also {expected[FACTORY_ID]}'s: two servos may share it)"
            if FACTORY_ID in expected
            else ""
        )
        hints.append(
            f"a servo answers on the factory ID 1{own}: probably a browned-out servo that was "
            f"{names}; fix with `hexapod servos set-id 1 {missing[0][0]}` with only it connected"
        )
    return ScanReport(bus.port_name, bus.baud_bps, found, missing, unexpected, tuple(hints))


def set_id(bus: ServoBus, old_id: int, new_id: int) -> None:
    if not 0 <= new_id < MAX_ID:
        raise HardwareError(f"a servo ID must be 0–{MAX_ID - 1}, not {new_id}")
    if not bus.ping(old_id)[0].ok:
        raise HardwareError(f"no servo answers on ID {old_id}")
    if old_id != new_id and bus.ping(new_id)[0].ok:
        raise HardwareError(f"ID {new_id} is taken: another servo answers on it")
    reply = bus.write1(old_id, Address.ID, new_id)
    if not reply.ok and not bus.ping(new_id)[0].ok:  # the reply comes from the new ID
        raise HardwareError(f"could not set ID {old_id} → {new_id} ({reply.comm.value})")
    if not bus.ping(new_id)[0].ok:
        raise HardwareError(f"servo does not answer on its new ID {new_id}")


def center(bus: ServoBus, ids: Sequence[int]) -> None:
    """Torque on and every servo to tick 512 at a slow speed (for mounting the horns)."""
    speed = speed_units(CENTER_SPEED_RAD_S)
    for servo_id in ids:
        for address, value, size in (
            (Address.MOVING_SPEED, speed, 2),
            (Address.TORQUE_ENABLE, 1, 1),
            (Address.GOAL_POSITION, CENTER_TICKS, 2),
        ):
            write = bus.write2 if size == 2 else bus.write1
            reply = write(servo_id, address, value)
            if not reply.ok:
                raise HardwareError(f"servo {servo_id}: centring failed ({reply.comm.value})")


def read_telemetry(bus: ServoBus, servo_id: int) -> tuple[Telemetry | None, int, str]:
    """(telemetry or None, error byte, comm words) of one servo (tried up to 3 times)."""
    for _ in range(TRIES):
        reply = bus.read(servo_id, TELEMETRY_START, TELEMETRY_LENGTH)
        if reply.ok:
            break
    if not reply.ok or len(reply.data) != TELEMETRY_LENGTH:
        return None, 0, reply.comm.value
    return Telemetry.decode(reply.data), reply.error, "ok"


def calibrate(bus: ServoBus, base: Calibration) -> Calibration:
    """Switch the torque off and take the pose the robot is held in as every joint's zero
    (offset = present − 512); IDs, directions and limits come from ``base``."""
    bus.broadcast1(Address.TORQUE_ENABLE, 0)
    servos = []
    for servo in base.servos:
        telemetry, _, comm = read_telemetry(bus, servo.servo_id)
        if telemetry is None:
            raise HardwareError(f"servo {servo.servo_id} ({servo.joint}): {comm}")
        servos.append(replace(servo, offset_ticks=telemetry.position_ticks - CENTER_TICKS))
    return Calibration(tuple(servos))


def monitor_rows(bus: ServoBus, calibration: Calibration) -> list[str]:
    """One table: joint, ID, position (tick, deg from the joint zero), load, volts, °C, errors."""
    rows = [
        f"{'joint':10s} {'id':>3s} {'tick':>5s} {'deg':>7s} {'load%':>6s} {'V':>5s} "
        f"{'°C':>4s}  errors"
    ]
    for servo in calibration.servos:
        telemetry, error, comm = read_telemetry(bus, servo.servo_id)
        if telemetry is None:
            rows.append(f"{servo.joint:10s} {servo.servo_id:3d}  {comm}")
            continue
        deg = servo.direction * (telemetry.position_ticks - CENTER_TICKS - servo.offset_ticks)
        deg_f = deg * RAD_PER_TICK * 180.0 / 3.141592653589793
        errors = ", ".join(k.value for k in faults_of(error)) or "-"
        rows.append(
            f"{servo.joint:10s} {servo.servo_id:3d} {telemetry.position_ticks:5d} {deg_f:7.1f} "
            f"{100 * telemetry.load_fraction:6.1f} {telemetry.voltage_v:5.1f} "
            f"{telemetry.temperature_c:4d}  {errors}"
        )
    return rows
