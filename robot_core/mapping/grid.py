"""The two grids of thesis 3.10 and their one pair of world ↔ cell transforms, cell codes.

Both grids are centred on the robot's start (world origin): the occupancy map is 400 × 400
cells of 0.05 m, the planning map 200 × 200 cells of 0.1 m, both covering x, y ∈ [−10, 10) m.
Arrays are indexed ``grid[ix, iy]``: ``ix`` counts along world x, ``iy`` along world y, cell
(0, 0) has its corner at (x_min, y_min). Planning cell (i, j) covers occupancy cells
(2i … 2i+1, 2j … 2j+1).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


class CellState(IntEnum):
    """The three states of an occupancy cell (``OccupancyMap.states()``)."""

    FREE = 0
    OCCUPIED = 1
    UNKNOWN = 2


@dataclass(frozen=True)
class GridSpec:
    """A square grid of ``size_cells`` × ``size_cells`` cells of ``resolution_m``, centred on 0."""

    size_cells: int
    resolution_m: float

    def __post_init__(self) -> None:
        if self.size_cells < 1 or self.resolution_m <= 0:
            raise ConfigError("grid size must be >= 1 cell and resolution > 0")

    @property
    def min_m(self) -> float:
        """World coordinate of the grid's lower edge, on both axes."""
        return -0.5 * self.size_cells * self.resolution_m

    @property
    def shape(self) -> tuple[int, int]:
        return (self.size_cells, self.size_cells)

    def world_to_cell(self, xy_m: npt.ArrayLike) -> tuple[IntArray, npt.NDArray[np.bool_]]:
        """Cell indices (N, 2) as (ix, iy) of world points (N, 2) in metres, and an in-grid mask.

        Indices of points outside the grid are clipped to the edge; use the mask.
        """
        xy = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        n = self.size_cells
        with np.errstate(invalid="ignore"):
            f = np.floor((xy - self.min_m) * (1.0 / self.resolution_m))
            fx, fy = f[:, 0], f[:, 1]
            inside = (fx >= 0) & (fx < n) & (fy >= 0) & (fy < n)
        if not inside.all():
            f = np.nan_to_num(f, nan=0.0, posinf=n - 1, neginf=0.0)
            np.clip(f, 0, n - 1, out=f)
        cells = f.astype(np.intp)
        return cells, inside

    def cell_to_world(self, cells: npt.ArrayLike) -> FloatArray:
        """World coordinates (N, 2) of the centres of cells (N, 2) given as (ix, iy)."""
        c = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        return np.asarray(self.min_m + (c + 0.5) * self.resolution_m)

    def flat_index(self, cells: IntArray) -> IntArray:
        """Index into ``grid.ravel()`` of cells (N, 2)."""
        return np.asarray(cells[:, 0] * self.size_cells + cells[:, 1])


#: The thesis's grids (3.10).
OCCUPANCY_GRID = GridSpec(400, 0.05)
PLANNING_GRID = GridSpec(200, 0.10)
