"""The replay's clock: position in the recording, speed, play/pause, seek and loop — pure.

The owner calls :meth:`Timeline.advance` with the wall time that passed; it returns the
span of recording time to publish. Positions are seconds from the recording's first message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MIN_SPEED = 0.1
MAX_SPEED = 10.0


@dataclass
class Step:
    """What to publish after one :meth:`Timeline.advance`."""

    start_s: float
    end_s: float
    """Publish the messages with ``start_s < t ≤ end_s``."""
    wrapped: bool = False
    """The replay looped: the owner refreshes everything at ``end_s`` (like a seek)."""


class Timeline:
    def __init__(self, duration_s: float, speed: float = 1.0, loop: bool = False) -> None:
        if not math.isfinite(duration_s) or duration_s < 0:
            raise ValueError(f"recording duration must be ≥ 0, not {duration_s}")
        self.duration_s = duration_s
        self.speed = check_speed(speed)
        self.loop = loop
        self.position_s = 0.0
        self.playing = True

    def advance(self, wall_dt_s: float) -> Step:
        start = self.position_s
        if not self.playing:
            return Step(start, start)
        end = start + max(0.0, wall_dt_s) * self.speed
        if end < self.duration_s:
            self.position_s = end
            return Step(start, end)
        if self.loop and self.duration_s > 0:
            self.position_s = math.fmod(end, self.duration_s)
            return Step(start, self.position_s, wrapped=True)
        self.position_s = self.duration_s
        self.playing = False
        return Step(start, self.duration_s)

    def seek(self, position_s: float) -> float:
        if not math.isfinite(position_s):
            raise ValueError(f"seek position must be a number, not {position_s}")
        self.position_s = min(max(0.0, position_s), self.duration_s)
        return self.position_s

    def play(self) -> None:
        if self.position_s >= self.duration_s:
            self.position_s = 0.0
        self.playing = True

    def pause(self) -> None:
        self.playing = False

    def set_speed(self, speed: float) -> None:
        self.speed = check_speed(speed)


def check_speed(speed: float) -> float:
    if not math.isfinite(speed) or not MIN_SPEED <= speed <= MAX_SPEED:
        raise ValueError(f"replay speed must be within {MIN_SPEED}–{MAX_SPEED}×, not {speed}")
    return float(speed)
