"""Mode 2 ⇄ mode 4 hysteresis: when may a stopped robot walk on?

Mode 2 stops (hands over to mode 4) as soon as its corridor holds an obstacle. Handing back
on the first tick that corridor looks clear makes the robot flap at an obstacle standing near
the corridor's end: the map cell flickers, the robot steps, stops, steps. So the way back asks
more: the corridor stretched by a margin (:func:`release_corridor`) must be clear, without a
break, for a minimum time (:class:`ClearFor`). Both are pure; :class:`ObstacleStop` uses them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from robot_core.config import CorridorConfig


def release_corridor(corridor: CorridorConfig, margin_m: float) -> CorridorConfig:
    """The corridor that must be clear before mode 4 hands back: ``margin_m`` longer."""
    return dataclasses.replace(corridor, distance_m=corridor.distance_m + margin_m)


@dataclass
class ClearFor:
    """True once a condition has held, without a break, for ``hold_s`` (robot-core's clock)."""

    hold_s: float
    since_s: float | None = None

    def update(self, now_s: float, clear: bool) -> bool:
        if not clear:
            self.since_s = None
            return False
        if self.since_s is None:
            self.since_s = now_s
        return now_s - self.since_s >= self.hold_s - 1e-9

    def reset(self) -> None:
        self.since_s = None
