"""Ground contact per foot from the foot sensors (thesis 3.15: FSR voltage above 0.1 V).

With FSR voltages in the frame (``SensorFrame.fsr_voltage_v``) a foot touches when its voltage
exceeds ``FsrConfig.contact_threshold_v``; a backend without FSRs gives the normal force
instead, thresholded at ``FsrConfig.force_threshold_n``.
"""

from __future__ import annotations

import numpy as np

from robot_core.config import FsrConfig
from robot_core.hardware import SensorFrame


def fsr_voltages(frame: SensorFrame) -> np.ndarray | None:
    """The six FSR voltages (V) of the frame, or None when the backend has no FSRs."""
    raw = frame.fsr_voltage_v
    if raw is None:
        return None
    v = np.asarray(raw, dtype=float)
    return v if v.shape == (6,) else None


def foot_contacts(frame: SensorFrame, config: FsrConfig) -> tuple[bool, ...]:
    """Contact per foot, in leg order. Non-finite readings count as no contact."""
    volts = fsr_voltages(frame)
    if volts is not None:
        threshold_v = config.contact_threshold_v
        # NaN compares false: no contact (the thresholds are positive).
        return tuple(v > threshold_v for v in volts.tolist())
    force = np.asarray(frame.foot_force_n, dtype=float)
    return tuple(f > config.force_threshold_n for f in force.tolist())
