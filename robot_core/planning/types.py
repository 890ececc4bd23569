"""The planner interface and its typed results (no exceptions for expected outcomes).

A plan is either :class:`PathFound` or :class:`NoPath`; ``NoPath.reason`` says why
(start or goal occupied, off the map, unreachable, or a failed path extraction). Cells are
``(row, col)`` of the planning map; costs are integer cost units (1000 per cell side, so
``cost / 1000 · resolution_m`` is the length in metres).
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

from robot_core.planning.grid import Cell


class NoPathReason(enum.Enum):
    """Why a planner returned no path."""

    START_OCCUPIED = "start_occupied"
    GOAL_OCCUPIED = "goal_occupied"
    START_OUT_OF_MAP = "start_out_of_map"
    GOAL_OUT_OF_MAP = "goal_out_of_map"
    UNREACHABLE = "unreachable"
    EXTRACTION_FAILED = "extraction_failed"
    NO_MAP = "no_map"


@dataclass(frozen=True)
class PathFound:
    """A path from start to goal, both included; ``cost`` in cost units (1000 per cell)."""

    cells: tuple[Cell, ...]
    cost: int


@dataclass(frozen=True)
class NoPath:
    """No path; ``reason`` is machine-readable, ``detail`` for humans."""

    reason: NoPathReason
    detail: str = ""


PlanResult = PathFound | NoPath


@dataclass
class PlannerStats:
    """Counters for benchmarks and tests; ``last_*`` refer to the latest :meth:`plan` call.

    An *expansion* is a vertex taken off the priority queue and made consistent (A*: closed;
    D* Lite: g set to rhs or to infinity). Stale lazy-deletion entries and key updates are not
    expansions.
    """

    expansions: int = 0
    last_expansions: int = 0
    plans: int = 0
    reinitialisations: int = 0
    extra: dict[str, int] = field(default_factory=dict)


class GridPlanner(Protocol):
    """A planner on the 8-connected planning map (see :mod:`robot_core.planning.grid`)."""

    stats: PlannerStats

    def set_map(self, grid: npt.NDArray[np.generic]) -> None:
        """Replace the whole planning map (uint8 cost values, or bool with True = lethal)."""

    def update_cells(self, changes: Iterable[tuple[Cell, int]]) -> int:
        """Apply ``((row, col), new_map_value)`` changes; return how many cells changed."""

    def update_map(self, grid: npt.NDArray[np.generic]) -> int:
        """Diff a new planning map against the current one and apply the changes."""

    def plan(self, start: Cell, goal: Cell) -> PlanResult:
        """Plan from ``start`` to ``goal`` on the current map."""


def check_endpoints(
    in_bounds_start: bool,
    in_bounds_goal: bool,
    start_free: bool,
    goal_free: bool,
) -> NoPath | None:
    """The typed refusal for bad endpoints, or ``None`` if start and goal are usable.

    ``*_free`` is only consulted for cells that are on the map.
    """
    if not in_bounds_start:
        return NoPath(NoPathReason.START_OUT_OF_MAP, "start cell is outside the planning map")
    if not in_bounds_goal:
        return NoPath(NoPathReason.GOAL_OUT_OF_MAP, "goal cell is outside the planning map")
    if not start_free:
        return NoPath(NoPathReason.START_OCCUPIED, "start cell is lethal (obstacle or margin)")
    if not goal_free:
        return NoPath(NoPathReason.GOAL_OCCUPIED, "goal cell is lethal (obstacle or margin)")
    return None
