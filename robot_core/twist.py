"""The body velocity request every mode produces and the gait executes (contract layer).

Body frame (docs/conventions.md): x forward, y left, yaw counter-clockwise.
"""

from __future__ import annotations

from dataclasses import dataclass

_STILL = 1e-6


@dataclass(frozen=True)
class Twist:
    """Body velocity in the body frame: forward (x), sideways (y, left) and yaw rate (z, CCW)."""

    forward_m_s: float = 0.0
    sideways_m_s: float = 0.0
    yaw_rate_rad_s: float = 0.0

    def is_zero(self) -> bool:
        return (
            abs(self.forward_m_s) < _STILL
            and abs(self.sideways_m_s) < _STILL
            and abs(self.yaw_rate_rad_s) < _STILL
        )


ZERO_TWIST = Twist()


__all__ = ["ZERO_TWIST", "Twist"]
