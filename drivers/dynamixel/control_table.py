"""The AX-12A's protocol 1.0 control table, instructions and status error bits: one definition
shared by the driver, the servo tools and the emulator (ROBOTIS e-manual, AX-12A)."""

from __future__ import annotations

from enum import IntEnum, IntFlag
from typing import Final

from robot_core.hardware.health import FaultKind

AX12_MODEL_NUMBER: Final = 12
BROADCAST_ID: Final = 0xFE
MAX_ID: Final = 253
FACTORY_ID: Final = 1
"""A servo that browned out and reset answers on ID 1 (KurtE/Phantom_Phoenix#3)."""


class Address(IntEnum):
    """Control-table addresses (bytes); two-byte values are little-endian."""

    MODEL_NUMBER = 0
    FIRMWARE = 2
    ID = 3
    BAUD_RATE = 4
    RETURN_DELAY = 5
    CW_ANGLE_LIMIT = 6
    CCW_ANGLE_LIMIT = 8
    TEMPERATURE_LIMIT = 11
    MIN_VOLTAGE = 12
    MAX_VOLTAGE = 13
    MAX_TORQUE = 14
    STATUS_RETURN_LEVEL = 16
    ALARM_LED = 17
    ALARM_SHUTDOWN = 18
    TORQUE_ENABLE = 24
    LED = 25
    GOAL_POSITION = 30
    MOVING_SPEED = 32
    TORQUE_LIMIT = 34
    PRESENT_POSITION = 36
    PRESENT_SPEED = 38
    PRESENT_LOAD = 40
    PRESENT_VOLTAGE = 42
    PRESENT_TEMPERATURE = 43
    REGISTERED = 44
    MOVING = 46
    LOCK = 47
    PUNCH = 48


TABLE_SIZE: Final = 50
EEPROM_END: Final = 24
"""Addresses below this are EEPROM (kept across power cycles)."""
TELEMETRY_START: Final = Address.PRESENT_POSITION
TELEMETRY_LENGTH: Final = 8
"""One read of 36..43: position(2) speed(2) load(2) voltage(1) temperature(1)."""
GOAL_LENGTH: Final = 4
"""One sync-write entry at 30..33: goal position(2) moving speed(2)."""


class Instruction(IntEnum):
    PING = 0x01
    READ = 0x02
    WRITE = 0x03
    REG_WRITE = 0x04
    ACTION = 0x05
    RESET = 0x06
    SYNC_WRITE = 0x83


class ErrorBit(IntFlag):
    """The error byte of a status packet."""

    INPUT_VOLTAGE = 1 << 0
    ANGLE_LIMIT = 1 << 1
    OVERHEATING = 1 << 2
    RANGE = 1 << 3
    CHECKSUM = 1 << 4
    OVERLOAD = 1 << 5
    INSTRUCTION = 1 << 6


FAULT_OF_BIT: Final[dict[ErrorBit, FaultKind]] = {
    ErrorBit.INPUT_VOLTAGE: FaultKind.INPUT_VOLTAGE,
    ErrorBit.ANGLE_LIMIT: FaultKind.ANGLE_LIMIT,
    ErrorBit.OVERHEATING: FaultKind.OVERHEATING,
    ErrorBit.RANGE: FaultKind.RANGE,
    ErrorBit.CHECKSUM: FaultKind.CHECKSUM,
    ErrorBit.OVERLOAD: FaultKind.OVERLOAD,
    ErrorBit.INSTRUCTION: FaultKind.INSTRUCTION,
}


def faults_of(error: int) -> tuple[FaultKind, ...]:
    """The fault kinds an error byte reports, lowest bit first."""
    return tuple(kind for bit, kind in FAULT_OF_BIT.items() if error & bit)


def baud_register(baud_bps: int) -> int:
    """Register 4's value for ``baud_bps`` (baud = 2 000 000 / (value + 1))."""
    value = round(2_000_000 / baud_bps) - 1
    if not 0 <= value <= 254:
        raise ValueError(f"an AX-12A cannot run at {baud_bps} bps")
    return value


def checksum(body: bytes) -> int:
    """Protocol 1.0 checksum of ``id, length, instruction/error, params``."""
    return (~sum(body)) & 0xFF


def packet(servo_id: int, code: int, params: bytes = b"") -> bytes:
    """An instruction (``code`` = instruction) or status (``code`` = error) packet."""
    body = bytes([servo_id, len(params) + 2, code]) + params
    return b"\xff\xff" + body + bytes([checksum(body)])
