"""A whole emulated PhantomX bus: 18 AX-12As with the calibration's IDs, optionally posed."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hexapod.drivers.dynamixel.calibration import Calibration
from hexapod.drivers.emulator.ax12 import EmulatedAx12
from hexapod.drivers.emulator.pty_bus import PtyBus


def phantomx_bus(
    calibration: Calibration,
    q_rad: npt.NDArray[np.float64] | None = None,
    step_s: float = 0.025,
    wire_baud_bps: float | None = None,
) -> PtyBus:
    """A :class:`PtyBus` of the robot's 18 servos, at joint angles ``q_rad`` (default: all
    at tick 512), each write moving a servo ``step_s`` worth of its moving speed."""
    ticks = calibration.to_ticks(q_rad) if q_rad is not None else np.full(18, 512)
    servos = []
    for servo_id, t in zip(calibration.ids, ticks, strict=True):
        servo = EmulatedAx12(servo_id, step_s=step_s)
        servo.position = int(t)
        servos.append(servo)
    return PtyBus(servos, wire_baud_bps=wire_baud_bps)
