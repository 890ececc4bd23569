"""One emulated AX-12A: its 50-byte control table, instruction handling and a simple motion model.

Motion is advanced by goal writes, not by the wall clock, so a run is deterministic for a given
command sequence: each write of a goal position (plain write or sync write) moves the present
position toward the goal by at most the moving speed × ``step_s`` (the nominal control
period), or all the way if that is closer. With the torque off nothing moves. Error bits are
computed like the servo does: input voltage outside the EEPROM limits, temperature above its
limit, a goal outside the angle limits, an out-of-range write, an unknown instruction, and an
injected overload.
"""

from __future__ import annotations

from dataclasses import dataclass

from hexapod.drivers.dynamixel.control_table import (
    AX12_MODEL_NUMBER,
    EEPROM_END,
    FACTORY_ID,
    TABLE_SIZE,
    Address,
    ErrorBit,
    Instruction,
)

#: AX-12A speed unit (rpm per unit) and position unit (degrees per tick).
RPM_PER_SPEED_UNIT = 0.111
DEG_PER_TICK = 300.0 / 1024.0
MAX_SPEED_UNITS = 1023


@dataclass
class Injection:
    """Faults a test switches on for one servo."""

    silent: bool = False
    """The servo stops answering (a timeout at the host)."""
    corrupt_checksum: bool = False
    """Its status packets carry a wrong checksum."""
    overload: bool = False
    """Report the overload bit (the real servo then also drops torque)."""


def _defaults(servo_id: int) -> bytearray:
    t = bytearray(TABLE_SIZE)
    t[Address.MODEL_NUMBER] = AX12_MODEL_NUMBER
    t[Address.FIRMWARE] = 24
    t[Address.ID] = servo_id
    t[Address.BAUD_RATE] = 1
    t[Address.RETURN_DELAY] = 250
    t[Address.CCW_ANGLE_LIMIT : Address.CCW_ANGLE_LIMIT + 2] = (1023).to_bytes(2, "little")
    t[Address.TEMPERATURE_LIMIT] = 70
    t[Address.MIN_VOLTAGE] = 60
    t[Address.MAX_VOLTAGE] = 140
    t[Address.MAX_TORQUE : Address.MAX_TORQUE + 2] = (1023).to_bytes(2, "little")
    t[Address.STATUS_RETURN_LEVEL] = 2
    t[Address.ALARM_LED] = 36
    t[Address.ALARM_SHUTDOWN] = 36
    t[Address.GOAL_POSITION : Address.GOAL_POSITION + 2] = (512).to_bytes(2, "little")
    t[Address.TORQUE_LIMIT : Address.TORQUE_LIMIT + 2] = (1023).to_bytes(2, "little")
    t[Address.PRESENT_POSITION : Address.PRESENT_POSITION + 2] = (512).to_bytes(2, "little")
    t[Address.PRESENT_VOLTAGE] = 111
    t[Address.PRESENT_TEMPERATURE] = 35
    t[Address.PUNCH] = 32
    return t


class EmulatedAx12:
    """The control table and behaviour of one servo (no I/O: :class:`PtyBus` carries packets)."""

    def __init__(self, servo_id: int = FACTORY_ID, step_s: float = 0.025) -> None:
        self.table = _defaults(servo_id)
        self.step_s = step_s
        self.inject = Injection()
        self.load_units = 40
        """Present load to report (0–1023, ≈ 0.1 % of max torque each)."""
        self._range_error = False

    # --- registers ----------------------------------------------------------------------

    @property
    def servo_id(self) -> int:
        return self.table[Address.ID]

    def word(self, address: int) -> int:
        return int.from_bytes(self.table[address : address + 2], "little")

    def _set_word(self, address: int, value: int) -> None:
        self.table[address : address + 2] = int(value).to_bytes(2, "little")

    @property
    def position(self) -> int:
        return self.word(Address.PRESENT_POSITION)

    @position.setter
    def position(self, ticks: int) -> None:
        self._set_word(Address.PRESENT_POSITION, ticks)
        self._set_word(Address.GOAL_POSITION, ticks)

    @property
    def torque_enabled(self) -> bool:
        return bool(self.table[Address.TORQUE_ENABLE])

    def set_voltage(self, volts: float) -> None:
        self.table[Address.PRESENT_VOLTAGE] = max(0, min(255, round(volts * 10)))

    def set_temperature(self, celsius: int) -> None:
        self.table[Address.PRESENT_TEMPERATURE] = max(0, min(255, celsius))

    # --- behaviour ----------------------------------------------------------------------

    def error_byte(self) -> int:
        t = self.table
        err = ErrorBit(0)
        volts = t[Address.PRESENT_VOLTAGE]
        if not t[Address.MIN_VOLTAGE] <= volts <= t[Address.MAX_VOLTAGE]:
            err |= ErrorBit.INPUT_VOLTAGE
        if t[Address.PRESENT_TEMPERATURE] > t[Address.TEMPERATURE_LIMIT]:
            err |= ErrorBit.OVERHEATING
        goal = self.word(Address.GOAL_POSITION)
        if not self.word(Address.CW_ANGLE_LIMIT) <= goal <= self.word(Address.CCW_ANGLE_LIMIT):
            err |= ErrorBit.ANGLE_LIMIT
        if self.inject.overload:
            err |= ErrorBit.OVERLOAD
        if self._range_error:
            err |= ErrorBit.RANGE
        return int(err)

    def _shutdown(self) -> bool:
        """The alarm-shutdown register's condition holds: the servo drops its torque."""
        return bool(self.error_byte() & self.table[Address.ALARM_SHUTDOWN])

    def read(self, address: int, length: int) -> bytes | None:
        """Registers ``address`` … ``address+length-1``, or None when out of range."""
        if length < 1 or address + length > TABLE_SIZE:
            return None
        if address <= Address.PRESENT_LOAD + 1 and address + length > Address.PRESENT_LOAD:
            self._set_word(Address.PRESENT_LOAD, self.load_units if self.torque_enabled else 0)
        return bytes(self.table[address : address + length])

    def write(self, address: int, data: bytes) -> bool:
        """Write registers (a write of the goal moves the servo one step); False if refused."""
        self._range_error = False
        if address + len(data) > TABLE_SIZE or address in (
            Address.MODEL_NUMBER,
            Address.PRESENT_POSITION,
        ):
            self._range_error = True
            return False
        if address == Address.ID and not 0 <= data[0] <= 253:
            self._range_error = True
            return False
        self.table[address : address + len(data)] = data
        if address <= Address.TORQUE_ENABLE < address + len(data) and self._shutdown():
            self.table[Address.TORQUE_ENABLE] = 0
        if address <= Address.GOAL_POSITION < address + len(data):
            self._move_one_step()
        return True

    def _move_one_step(self) -> None:
        if self._shutdown():
            self.table[Address.TORQUE_ENABLE] = 0
        if not self.torque_enabled:
            self._set_word(Address.PRESENT_SPEED, 0)
            return
        speed = self.word(Address.MOVING_SPEED) & 0x3FF or MAX_SPEED_UNITS
        ticks_per_s = speed * RPM_PER_SPEED_UNIT * 6.0 / DEG_PER_TICK
        max_step = max(1, int(ticks_per_s * self.step_s))
        present = self.word(Address.PRESENT_POSITION)
        goal = self.word(Address.GOAL_POSITION)
        goal = min(max(goal, self.word(Address.CW_ANGLE_LIMIT)), self.word(Address.CCW_ANGLE_LIMIT))
        move = max(-max_step, min(max_step, goal - present))
        self._set_word(Address.PRESENT_POSITION, present + move)
        units = min(
            MAX_SPEED_UNITS,
            round(abs(move) / self.step_s * DEG_PER_TICK / 6.0 / RPM_PER_SPEED_UNIT),
        )
        self._set_word(Address.PRESENT_SPEED, units | (0x400 if move < 0 else 0))
        self.table[Address.MOVING] = int(move != 0)

    def handle(self, instruction: int, params: bytes) -> tuple[int, bytes] | None:
        """Answer one instruction addressed to this servo: (error byte, params) or no reply."""
        if instruction == Instruction.PING:
            return self.error_byte(), b""
        if instruction == Instruction.READ and len(params) == 2:
            data = self.read(params[0], params[1])
            if data is None:
                return self.error_byte() | ErrorBit.RANGE, b""
            return self.error_byte(), data
        if instruction == Instruction.WRITE and len(params) >= 2:
            ok = self.write(params[0], params[1:])
            return self.error_byte() | (0 if ok else ErrorBit.RANGE), b""
        return self.error_byte() | ErrorBit.INSTRUCTION, b""

    def is_eeprom(self, address: int) -> bool:
        return address < EEPROM_END
