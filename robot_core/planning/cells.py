"""The planning map's cell codes and the one rule for which cells are blocked.

The 200 × 200 uint8 planning map (``robot_core.mapping.planning_map``) is written with these
codes and read by the planners, the navigator (goal and start checks) and the console; every
side imports them from here. Nav2-style names: ``FREE`` … ``MARGIN`` − 1 are traversable,
``MARGIN`` (the safety margin around an obstacle, thesis Fig. 3.9) and ``OBSTACLE`` are
lethal, ``UNKNOWN`` is unseen — passable as in the thesis (whose map starts empty) unless a
planner is configured otherwise (``PlannerConfig.unknown_is_traversable``).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
import numpy.typing as npt


class PlanCell(IntEnum):
    FREE = 0
    MARGIN = 253
    OBSTACLE = 254
    UNKNOWN = 255


def value_traversable(value: int, unknown_is_traversable: bool) -> bool:
    """Whether one planning-map value may be entered (see :func:`traversable_mask`)."""
    if value == PlanCell.UNKNOWN:
        return unknown_is_traversable
    return 0 <= value < PlanCell.MARGIN


def traversable_mask(
    grid: npt.NDArray[np.generic], unknown_is_traversable: bool
) -> npt.NDArray[np.bool_]:
    """Boolean mask of traversable cells for a planning map.

    ``grid`` is either a ``uint8`` map of :class:`PlanCell` codes or a ``bool`` map where
    ``True`` means lethal.
    """
    if grid.ndim != 2:
        raise ValueError(f"planning map must be 2-D, got shape {grid.shape}")
    if grid.dtype == np.bool_:
        return ~grid.astype(np.bool_, copy=False)
    # uint8 (the planning map) compares as is; other dtypes as int64 (no wrap-around)
    values = (
        grid.astype(np.uint8, copy=False)
        if grid.dtype == np.uint8
        else grid.astype(np.int64, copy=False)
    )
    mask = values < PlanCell.MARGIN
    if unknown_is_traversable:
        mask |= values == PlanCell.UNKNOWN
    return np.asarray(mask)


def is_blocked(
    plan: npt.NDArray[np.generic], unknown_is_traversable: bool = True
) -> npt.NDArray[np.bool_]:
    """Planning cells the robot (a point after inflation) must not enter: the complement of
    :func:`traversable_mask` (unknown cells passable by default, as the planner's default)."""
    return ~traversable_mask(plan, unknown_is_traversable)


__all__ = ["PlanCell", "is_blocked", "traversable_mask", "value_traversable"]
