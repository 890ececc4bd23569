"""Smoothing of the rotation command: first-order low-pass, then a rate limit (thesis 5.1).

The thesis saw a replan swing the rotation signal from +max to −max in one 10 Hz sample and
proposed a low-pass filter. Here the target yaw rate is first low-passed with time constant
``tau_s`` (exact discretisation ``α = 1 − exp(−dt / tau_s)``), then its change per step is
limited to ``max_yaw_accel_rad_s2 · dt``, then it is clamped to ``±max_yaw_rate_rad_s``.
Within 1e-4 rad/s of the target the low-pass snaps to it, so a stop reaches exactly 0.

Bound (tested): for any input sequence and any ``dt > 0``, consecutive outputs satisfy
``|ω_k − ω_{k−1}| ≤ max_yaw_accel_rad_s2 · dt_k`` and ``|ω_k| ≤ max_yaw_rate_rad_s``.
Yaw rates are about the world/body z axis, counter-clockwise positive, in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_core.errors import ConfigError

_SETTLE_RAD_S = 1e-4


@dataclass(frozen=True)
class RotationFilterConfig:
    """Limits of the rotation command. Defaults: ±0.5 rad/s, 1 rad/s² (full swing in 1 s)."""

    max_yaw_rate_rad_s: float = 0.5
    max_yaw_accel_rad_s2: float = 1.0
    tau_s: float = 0.2

    def __post_init__(self) -> None:
        if not (self.max_yaw_rate_rad_s > 0.0 and math.isfinite(self.max_yaw_rate_rad_s)):
            raise ConfigError("rotation.max_yaw_rate_rad_s must be finite and > 0")
        if not (self.max_yaw_accel_rad_s2 > 0.0 and math.isfinite(self.max_yaw_accel_rad_s2)):
            raise ConfigError("rotation.max_yaw_accel_rad_s2 must be finite and > 0")
        if not (self.tau_s >= 0.0 and math.isfinite(self.tau_s)):
            raise ConfigError("rotation.tau_s must be finite and >= 0 (0 disables the low-pass)")


class RotationFilter:
    """Stateful low-pass + rate limiter for the yaw-rate command (rad/s)."""

    def __init__(self, config: RotationFilterConfig | None = None) -> None:
        self.config = config if config is not None else RotationFilterConfig()
        self._value = 0.0

    @property
    def value(self) -> float:
        """The last output yaw rate (rad/s)."""
        return self._value

    def reset(self, value: float = 0.0) -> None:
        """Set the state (e.g. 0 after an e-stop), clamped to the rate limit."""
        m = self.config.max_yaw_rate_rad_s
        self._value = max(-m, min(m, value))

    def step(self, target_rad_s: float, dt_s: float) -> float:
        """Advance by ``dt_s`` (s, > 0) towards ``target_rad_s``; return the new yaw rate."""
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be > 0, got {dt_s}")
        cfg = self.config
        m = cfg.max_yaw_rate_rad_s
        target = max(-m, min(m, target_rad_s)) if math.isfinite(target_rad_s) else 0.0
        alpha = 1.0 if cfg.tau_s == 0.0 else 1.0 - math.exp(-dt_s / cfg.tau_s)
        smoothed = self._value + alpha * (target - self._value)
        if abs(smoothed - target) < _SETTLE_RAD_S:
            smoothed = target  # settle exactly (a stop must reach 0, not approach it forever)
        max_delta = cfg.max_yaw_accel_rad_s2 * dt_s
        delta = max(-max_delta, min(max_delta, smoothed - self._value))
        self._value = max(-m, min(m, self._value + delta))
        return self._value
