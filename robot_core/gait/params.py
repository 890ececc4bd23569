"""What the gait engine and its swing step share: the gait config, pattern and neutral feet."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.config import GaitConfig
from robot_core.gait.pattern import PATTERNS, GaitPattern

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class GaitParams:
    """What the engine needs: the gait config, the pattern and the neutral feet (body frame)."""

    config: GaitConfig
    pattern: GaitPattern
    neutral_feet: FloatArray

    @classmethod
    def from_config(cls, config: GaitConfig, neutral_feet: FloatArray) -> GaitParams:
        return cls(config, PATTERNS[config.pattern], np.array(neutral_feet, dtype=float))

    @property
    def stance_duration_s(self) -> float:
        swing = self.config.swing_duration_s
        return (
            swing * self.pattern.stance_to_swing_ratio
            + self.double_support_ticks * self.config.period_s
        )

    @property
    def double_support_ticks(self) -> int:
        """Ticks a group pattern keeps all feet down between two swings."""
        if not self.pattern.groups:
            return 0
        return round(self.config.double_support_s * self.config.rate_hz)


__all__ = ["GaitParams"]
