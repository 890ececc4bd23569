"""An AX-12 bus emulator for tests and benchmarks: servos behind a pseudo-terminal that speaks
Dynamixel protocol 1.0, driven by the real dynamixel-sdk (no hardware needed)."""

from hexapod.drivers.emulator.ax12 import EmulatedAx12, Injection
from hexapod.drivers.emulator.phantomx import phantomx_bus
from hexapod.drivers.emulator.pty_bus import PtyBus

__all__ = ["EmulatedAx12", "Injection", "PtyBus", "phantomx_bus"]
