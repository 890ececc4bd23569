"""A mission: an ordered list of waypoints walked one after the other, optionally looping (a
patrol). Pure bookkeeping; robot-core's runtime hands each waypoint to the navigator as its goal
and calls :meth:`Mission.advance` when the navigator reports the goal reached."""

from __future__ import annotations

from dataclasses import dataclass, field

from robot_core.errors import InvalidCommand

XY = tuple[float, float]
MAX_WAYPOINTS = 100


@dataclass
class Mission:
    waypoints: tuple[XY, ...]
    loop: bool = False
    tolerance_m: float | None = None
    index: int = 0
    """The waypoint being walked to (== len(waypoints) once a non-looping mission is done)."""
    laps: int = 0
    """Completed passes over every waypoint."""
    visited: list[int] = field(default_factory=list)
    """Waypoint indices in the order they were reached."""

    def __post_init__(self) -> None:
        if not 1 <= len(self.waypoints) <= MAX_WAYPOINTS:
            raise InvalidCommand(
                f"a mission needs 1 to {MAX_WAYPOINTS} waypoints, not {len(self.waypoints)}"
            )
        if self.loop and len(self.waypoints) < 2:
            raise InvalidCommand("a looping mission needs at least 2 waypoints")

    @property
    def done(self) -> bool:
        return self.index >= len(self.waypoints)

    @property
    def current(self) -> XY | None:
        return None if self.done else self.waypoints[self.index]

    def advance(self) -> XY | None:
        """The current waypoint was reached: the next one, or None when the mission is done."""
        if self.done:
            return None
        self.visited.append(self.index)
        self.index += 1
        if self.index == len(self.waypoints):
            self.laps += 1
            if self.loop:
                self.index = 0
        return self.current


__all__ = ["MAX_WAYPOINTS", "Mission"]
