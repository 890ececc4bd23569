"""AX-12A units ↔ SI: 0–1023 ticks over 300° (512 at the centre), speed and load units."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

CENTER_TICKS: Final = 512
MAX_TICKS: Final = 1023
RAD_PER_TICK: Final = math.radians(300.0) / 1024.0
RAD_S_PER_SPEED_UNIT: Final = 0.111 * 2.0 * math.pi / 60.0
"""Moving/present speed unit: 0.111 rpm."""
MAX_SPEED_UNITS: Final = 1023
MIN_SPEED_UNITS: Final = 1
"""A moving speed of 0 means "full speed, no speed control" on the AX-12A: never sent."""


def speed_units(speed_rad_s: float) -> int:
    """Moving speed register value for ``speed_rad_s`` (≥ 1: never the full-speed 0)."""
    if not math.isfinite(speed_rad_s) or speed_rad_s < 0:
        raise ValueError(f"a moving speed must be finite and ≥ 0, not {speed_rad_s}")
    return max(MIN_SPEED_UNITS, min(MAX_SPEED_UNITS, round(speed_rad_s / RAD_S_PER_SPEED_UNIT)))


def signed_magnitude(value: int) -> int:
    """Present speed/load: bits 0–9 magnitude, bit 10 set for the CW direction (negative)."""
    magnitude = value & 0x3FF
    return -magnitude if value & 0x400 else magnitude


@dataclass(frozen=True)
class Telemetry:
    """One read of registers 36–43 of one servo, in servo units and SI where natural."""

    position_ticks: int
    speed_units: int
    """Signed: negative is clockwise."""
    load_fraction: float
    """Signed share of the maximum torque (−1…1), inferred by the servo from its motor output."""
    voltage_v: float
    temperature_c: int

    @staticmethod
    def decode(data: bytes | list[int]) -> Telemetry:
        b = bytes(data)
        if len(b) != 8:
            raise ValueError(f"telemetry is 8 bytes (registers 36–43), got {len(b)}")
        return Telemetry(
            position_ticks=b[0] | b[1] << 8,
            speed_units=signed_magnitude(b[2] | b[3] << 8),
            load_fraction=signed_magnitude(b[4] | b[5] << 8) / 1023.0,
            voltage_v=b[6] / 10.0,
            temperature_c=b[7],
        )
