"""The simulated IMU's imperfections: white noise, turn-on bias and bias random walk.

A pure model of an MPU-6050-class part (numbers in :class:`robot_core.config.SensorNoiseConfig`)
applied to the simulator's exact readings. One reading is the mean over a control period
``T``, so white noise of spectral density ``N`` (unit/√Hz) gives ``σ = N · √(1 / (2T))`` per
reading (the equivalent noise bandwidth of a ``T``-average is ``1 / (2T)``). The biases are
drawn per reset (σ of the turn-on value) and move as a random walk of ``σ_walk · √dt`` per
reading. ``ImuNoise(None, …)`` (ideal sensors) passes the readings through unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from robot_core.config import SensorNoiseConfig
from robot_core.hardware.interface import FloatArray


def white_sigma(density_per_rthz: float, period_s: float) -> float:
    """σ of one reading averaged over ``period_s`` of white noise with this density."""
    return density_per_rthz * math.sqrt(1.0 / (2.0 * period_s))


class ImuNoise:
    """Noise, bias and bias drift of a gyro and an accelerometer, seeded per reset."""

    def __init__(self, config: SensorNoiseConfig | None, period_s: float) -> None:
        self.config = config
        self.period_s = period_s
        self._rng = np.random.default_rng(0)
        self.gyro_bias_rad_s: FloatArray = np.zeros(3)
        self.accel_bias_m_s2: FloatArray = np.zeros(3)

    @property
    def ideal(self) -> bool:
        return self.config is None

    def reset(self, rng: np.random.Generator) -> None:
        """Draw a new part's turn-on biases from ``rng`` (the run's seeded stream)."""
        self._rng = rng
        cfg = self.config
        if cfg is None:
            return
        self.gyro_bias_rad_s = rng.normal(0.0, cfg.gyro_bias_rad_s, 3)
        self.accel_bias_m_s2 = rng.normal(0.0, cfg.accel_bias_m_s2, 3)

    def apply(
        self, gyro_rad_s: FloatArray, accel_m_s2: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The part's readings for the exact mean rate and specific force of one period."""
        cfg = self.config
        if cfg is None:
            return gyro_rad_s, accel_m_s2
        rng, dt = self._rng, self.period_s
        self.gyro_bias_rad_s = self.gyro_bias_rad_s + rng.normal(
            0.0, cfg.gyro_bias_walk_rad_s_rts * math.sqrt(dt), 3
        )
        self.accel_bias_m_s2 = self.accel_bias_m_s2 + rng.normal(
            0.0, cfg.accel_bias_walk_m_s2_rts * math.sqrt(dt), 3
        )
        gyro = (
            gyro_rad_s
            + self.gyro_bias_rad_s
            + rng.normal(0.0, white_sigma(cfg.gyro_noise_density_rad_s_rthz, dt), 3)
        )
        accel = (
            accel_m_s2
            + self.accel_bias_m_s2
            + rng.normal(0.0, white_sigma(cfg.accel_noise_density_m_s2_rthz, dt), 3)
        )
        return gyro, accel
