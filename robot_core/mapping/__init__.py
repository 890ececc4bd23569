"""Mapping: the thesis's 400 × 400 occupancy grid (log-odds, three states, ray clearing) and
the 200 × 200 inflated planning map, plus the depth-frame → map pipeline.

Grids are indexed ``grid[ix, iy]`` (ix along world x); ``OCCUPANCY_GRID`` / ``PLANNING_GRID``
hold the one pair of world ↔ cell transforms.
"""

from robot_core.mapping.grid import (
    OCCUPANCY_GRID,
    PLANNING_GRID,
    CellState,
    GridSpec,
)
from robot_core.mapping.occupancy import IntegrationStats, MappingConfig, OccupancyMap, trace_rays
from robot_core.mapping.pipeline import DepthMapper, FrameReport, PerceptionConfig
from robot_core.mapping.planning_map import inflate, planning_map
from robot_core.planning.cells import PlanCell, is_blocked

__all__ = [
    "OCCUPANCY_GRID",
    "PLANNING_GRID",
    "CellState",
    "DepthMapper",
    "FrameReport",
    "GridSpec",
    "IntegrationStats",
    "MappingConfig",
    "OccupancyMap",
    "PerceptionConfig",
    "PlanCell",
    "inflate",
    "is_blocked",
    "planning_map",
    "trace_rays",
]
