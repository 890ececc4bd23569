"""Grid planning: D* Lite, A*, any-angle shortening on the 8-connected planning map (pure).

Cells are ``(row, col)`` of the planning map; grid ↔ world conversion belongs to mapping.
"""

from robot_core.planning.any_angle import line_of_sight, polyline_length, shorten_path
from robot_core.planning.astar import AStarPlanner
from robot_core.planning.dstar_lite import DStarLitePlanner
from robot_core.planning.grid import (
    DIAGONAL_COST,
    FREE,
    LETHAL,
    MARGIN,
    ORTHOGONAL_COST,
    UNKNOWN,
    Cell,
    GridGraph,
    PlannerConfig,
    octile,
    traversable_mask,
)
from robot_core.planning.types import (
    GridPlanner,
    NoPath,
    NoPathReason,
    PathFound,
    PlannerStats,
    PlanResult,
)

__all__ = [
    "DIAGONAL_COST",
    "FREE",
    "LETHAL",
    "MARGIN",
    "ORTHOGONAL_COST",
    "UNKNOWN",
    "AStarPlanner",
    "Cell",
    "DStarLitePlanner",
    "GridGraph",
    "GridPlanner",
    "NoPath",
    "NoPathReason",
    "PathFound",
    "PlanResult",
    "PlannerConfig",
    "PlannerStats",
    "line_of_sight",
    "octile",
    "polyline_length",
    "shorten_path",
    "traversable_mask",
]
