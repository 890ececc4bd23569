"""``ServoBus``: the protocol 1.0 bus through the real dynamixel-sdk, with typed results.

One object owns the port (the SDK's port is not thread-safe); every call is one transaction.
The SDK's own reply timeout is ``tx time + 2 × 16 ms + 2 ms`` (its ``LATENCY_TIMER``
constant, for an FTDI adapter at the default 16 ms latency timer; it reads no latency file):
:class:`_Port` replaces it by ``tx time + reply_timeout_ms`` so a missing servo costs
milliseconds, not 34 ms. Set the adapter's latency timer to 1 ms (docs/hardware.md).

The SDK waits for a reply by polling the port with a zero timeout, spinning a CPU core (and,
in one process with other Python threads, starving them of the GIL). :class:`_Port` waits
in ``select`` for up to :data:`WAIT_SLICE_S` when nothing has arrived yet instead.
"""

from __future__ import annotations

import logging
import select
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

from dynamixel_sdk import (
    COMM_RX_CORRUPT,
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    GroupSyncWrite,
    PacketHandler,
    PortHandler,
)

from hexapod.drivers.dynamixel.control_table import BROADCAST_ID, GOAL_LENGTH, Address
from robot_core.errors import HardwareError

log = logging.getLogger(__name__)

WAIT_SLICE_S = 0.0005


class Comm(Enum):
    """How one transaction ended."""

    OK = "ok"
    TIMEOUT = "no reply"
    CORRUPT = "corrupt reply"
    FAILED = "transmit failed"


def _comm(result: int) -> Comm:
    if result == COMM_SUCCESS:
        return Comm.OK
    if result == COMM_RX_TIMEOUT:
        return Comm.TIMEOUT
    if result == COMM_RX_CORRUPT:
        return Comm.CORRUPT
    return Comm.FAILED


@dataclass(frozen=True)
class Reply:
    """The outcome of one read or write: data (reads), the servo's error byte, the comm."""

    comm: Comm
    error: int = 0
    data: bytes = b""

    @property
    def ok(self) -> bool:
        return self.comm is Comm.OK


class _Port(PortHandler):
    def __init__(self, port_name: str, reply_timeout_ms: float) -> None:
        super().__init__(port_name)
        self.reply_timeout_ms = reply_timeout_ms

    def setPacketTimeout(self, packet_length: int) -> None:
        self.packet_start_time = self.getCurrentTime()
        self.packet_timeout = self.tx_time_per_byte * packet_length + self.reply_timeout_ms

    def readPort(self, length: int) -> bytes:
        if self.ser.in_waiting == 0:
            select.select([self.ser.fileno()], [], [], WAIT_SLICE_S)
        data: bytes = self.ser.read(length)
        return data


class ServoBus:
    """An open protocol 1.0 bus at ``baud_bps`` on ``port``."""

    def __init__(self, port: str, baud_bps: int, reply_timeout_ms: float = 5.0) -> None:
        self.port_name = port
        self.baud_bps = baud_bps
        self._port = _Port(port, reply_timeout_ms)
        self._ph = PacketHandler(1.0)
        self._open = False
        try:
            opened = self._port.openPort() and self._port.setBaudRate(baud_bps)
        except Exception as exc:  # pyserial raises SerialException (an OSError) or ValueError
            raise HardwareError(f"cannot open the servo bus {port}: {exc}") from exc
        if not opened:
            raise HardwareError(f"cannot open the servo bus {port} at {baud_bps} bps")
        self._open = True

    @property
    def is_open(self) -> bool:
        return self._open

    def close(self) -> None:
        if self._open:
            self._open = False
            self._port.closePort()

    def _check(self) -> None:
        if not self._open:
            raise HardwareError(f"the servo bus {self.port_name} is closed")

    def ping(self, servo_id: int) -> tuple[Reply, int]:
        """(reply, model number) of ``servo_id``; the SDK pings, then reads register 0."""
        self._check()
        model, result, error = self._ph.ping(self._port, servo_id)
        return Reply(_comm(result), error), int(model)

    def read(self, servo_id: int, address: int, length: int) -> Reply:
        self._check()
        data, result, error = self._ph.readTxRx(self._port, servo_id, address, length)
        return Reply(_comm(result), error, bytes(data or b""))

    def write1(self, servo_id: int, address: int, value: int) -> Reply:
        self._check()
        result, error = self._ph.write1ByteTxRx(self._port, servo_id, address, value)
        return Reply(_comm(result), error)

    def write2(self, servo_id: int, address: int, value: int) -> Reply:
        self._check()
        result, error = self._ph.write2ByteTxRx(self._port, servo_id, address, value)
        return Reply(_comm(result), error)

    def broadcast1(self, address: int, value: int) -> None:
        """Write one byte to every servo at once (no reply), e.g. torque off."""
        self._check()
        self._ph.write1ByteTxOnly(self._port, BROADCAST_ID, address, value)

    def sync_write_goals(self, goals: Sequence[tuple[int, int, int]]) -> None:
        """One SYNC WRITE of (id, goal position ticks, moving speed units) for every servo."""
        self._check()
        group = GroupSyncWrite(self._port, self._ph, Address.GOAL_POSITION, GOAL_LENGTH)
        for servo_id, position, speed in goals:
            if speed < 1:
                raise ValueError(f"moving speed {speed} for servo {servo_id}: 0 is full speed")
            group.addParam(
                servo_id, [position & 0xFF, position >> 8 & 0xFF, speed & 0xFF, speed >> 8]
            )
        result = group.txPacket()
        if result != COMM_SUCCESS:
            raise HardwareError(f"sync write on {self.port_name} failed (SDK result {result})")
