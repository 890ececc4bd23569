"""Typed hardware health a backend reports with each frame: servo faults and battery voltage.

A real servo bus reports faults (the AX-12A's error bits, a servo that stops answering, a
corrupt reply); robot-core reads only these types, never the backend that produced them, and
stops safely when a fault is present (:mod:`robot_core.runtime.guard`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Protocol, runtime_checkable

from robot_core.model import JOINT_NAMES


class FaultKind(Enum):
    """What went wrong with one servo. The value is the words the console shows."""

    INPUT_VOLTAGE = "input voltage out of range"
    ANGLE_LIMIT = "angle limit"
    OVERHEATING = "overheating"
    RANGE = "instruction out of range"
    CHECKSUM = "servo received a bad checksum"
    OVERLOAD = "overload"
    INSTRUCTION = "unknown instruction"
    NO_REPLY = "not answering"
    CORRUPT_REPLY = "corrupt reply (bad checksum)"


@dataclass(frozen=True)
class ServoFault:
    """A fault of the servo ``servo_id`` driving joint ``joint`` (flat index, model order)."""

    servo_id: int
    joint: int
    kind: FaultKind

    def describe(self) -> str:
        return f"servo {self.servo_id} ({JOINT_NAMES[self.joint]}): {self.kind.value}"


@dataclass(frozen=True)
class HardwareHealth:
    """Faults present now (empty when all is well) and the supply voltage, if measured."""

    faults: tuple[ServoFault, ...] = ()
    battery_v: float | None = None


@runtime_checkable
class TorqueControl(Protocol):
    """A backend whose servos' torque robot-core can switch (policy on a latched e-stop)."""

    def set_torque(self, enabled: bool) -> None: ...
