"""A pseudo-terminal that behaves like a Dynamixel protocol 1.0 bus of emulated AX-12As.

The host side opens :attr:`PtyBus.port_path` with the real dynamixel-sdk (``PortHandler``);
a thread on the master side parses instruction packets (``FF FF id len inst params chk``),
answers PING, READ and WRITE with status packets (``FF FF id len error params chk``), applies
SYNC WRITE and broadcast WRITE (no reply), and stays silent for IDs it does not have, so the host
times out exactly as on a real bus. A packet with a wrong checksum gets a status with the
checksum error bit, like the real servo.

Timing: a reply leaves only after the servo's return delay (register 5, 2 µs units; the
factory 500 µs until the driver lowers it). With ``wire_baud_bps`` set, every byte also
occupies the emulated half-duplex bus for 10 bit times and a reply waits until the request
has been "transmitted" and the bus is free, so timings measured through the pty include what
a real bus at that baud would cost; ``None`` transmits in no time.
"""

from __future__ import annotations

import contextlib
import logging
import os
import select
import threading
import time
import tty
from collections.abc import Iterable

from hexapod.drivers.dynamixel.control_table import (
    BROADCAST_ID,
    ErrorBit,
    Instruction,
    checksum,
    packet,
)
from hexapod.drivers.emulator.ax12 import EmulatedAx12

log = logging.getLogger(__name__)

_POLL_S = 0.05
_SPIN_S = 0.0003


class PtyBus:
    """Emulated servos behind a pty; use as a context manager or call :meth:`close`."""

    def __init__(self, servos: Iterable[EmulatedAx12], wire_baud_bps: float | None = None) -> None:
        self.servos: dict[int, EmulatedAx12] = {}
        for servo in servos:
            if servo.servo_id in self.servos:
                raise ValueError(f"two emulated servos share ID {servo.servo_id}")
            self.servos[servo.servo_id] = servo
        self.wire_baud_bps = wire_baud_bps
        self.packets_seen = 0
        self.lock = threading.Lock()
        """Held while a packet is handled: take it to change servos from a test."""
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.port_path = os.ttyname(self._slave)
        self._stop = threading.Event()
        self._bus_free_at = 0.0
        self._thread = threading.Thread(target=self._serve, name="ax12-emulator", daemon=True)
        self._thread.start()

    def __enter__(self) -> PtyBus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def servo(self, servo_id: int) -> EmulatedAx12:
        return self.servos[servo_id]

    def close(self) -> None:
        """Stop the thread and close both ends of the pty; calling it twice is harmless."""
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)

    # --- the serving thread -------------------------------------------------------------

    def _serve(self) -> None:
        buffer = bytearray()
        while not self._stop.is_set():
            try:
                ready, _, _ = select.select([self._master], [], [], _POLL_S)
                if not ready:
                    continue
                chunk = os.read(self._master, 4096)
            except OSError:
                return
            arrived = time.perf_counter()
            buffer.extend(chunk)
            while (pkt := _take_packet(buffer)) is not None:
                self._handle(pkt, arrived)

    def _wire_s(self, n_bytes: int) -> float:
        return 0.0 if self.wire_baud_bps is None else n_bytes * 10.0 / self.wire_baud_bps

    def _handle(self, pkt: bytes, arrived: float) -> None:
        self.packets_seen += 1
        servo_id, instruction, params = pkt[2], pkt[4], pkt[5:-1]
        request_end = max(arrived, self._bus_free_at) + self._wire_s(len(pkt))
        self._bus_free_at = request_end
        with self.lock:
            servo = self.servos.get(servo_id)
            if checksum(pkt[2:-1]) != pkt[-1]:
                if servo is not None and not servo.inject.silent:
                    self._reply(servo, servo.error_byte() | ErrorBit.CHECKSUM, b"", request_end)
                return
            if servo_id == BROADCAST_ID:  # applied by every servo, answered by none
                if instruction == Instruction.SYNC_WRITE:
                    self._sync_write(params)
                elif instruction == Instruction.WRITE and len(params) >= 2:
                    for each in self.servos.values():
                        each.write(params[0], params[1:])
                return
            if servo is None or servo.inject.silent:
                return
            answer = servo.handle(instruction, params)
            if servo.servo_id != servo_id:  # its ID was rewritten: it answers on the new one
                del self.servos[servo_id]
                self.servos[servo.servo_id] = servo
            if answer is not None:
                self._reply(servo, answer[0], answer[1], request_end)

    def _sync_write(self, params: bytes) -> None:
        if len(params) < 2:
            return
        address, length = params[0], params[1]
        entries = params[2:]
        if length == 0 or len(entries) % (length + 1):
            log.warning("emulator: malformed sync write of %d bytes", len(params))
            return
        for k in range(0, len(entries), length + 1):
            servo = self.servos.get(entries[k])
            if servo is not None:
                servo.write(address, entries[k + 1 : k + 1 + length])

    def _reply(self, servo: EmulatedAx12, error: int, data: bytes, request_end: float) -> None:
        reply = bytearray(packet(servo.servo_id, error, data))
        if servo.inject.corrupt_checksum:
            reply[-1] ^= 0x5A
        start = request_end + servo.table[5] * 2e-6
        done = max(start, self._bus_free_at) + self._wire_s(len(reply))
        self._bus_free_at = done
        # Sleep through most of a long wait (slow bauds, return delay), spin only the last bit.
        if done - time.perf_counter() > _SPIN_S:
            time.sleep(done - time.perf_counter() - _SPIN_S)
        while time.perf_counter() < done:
            pass
        os.write(self._master, bytes(reply))


def _take_packet(buffer: bytearray) -> bytes | None:
    """Remove and return the first complete packet in ``buffer`` (dropping leading noise)."""
    while True:
        start = buffer.find(b"\xff\xff")
        if start < 0:
            del buffer[: max(0, len(buffer) - 1)]
            return None
        del buffer[:start]
        if len(buffer) < 4:
            return None
        if buffer[2] == 0xFF:  # three 0xFF: the header starts one later
            del buffer[0]
            continue
        total = buffer[3] + 4
        if len(buffer) < total:
            return None
        pkt = bytes(buffer[:total])
        del buffer[:total]
        return pkt
