"""Log-odds occupancy map (thesis 3.10, made probabilistic as its future work asks).

Points in the world frame are sorted by their height above the floor plane: between
``min_obstacle_height_m`` and ``max_obstacle_height_m`` they are *hits* (occupied), within
``floor_tolerance_m`` of it they are *floor returns* (free); the rest are ignored. Every ray
from the sensor to a hit or a floor return lowers the log-odds of the cells it passes through
(the thesis's removal by tracing from each new hit back to the robot, Fig. 3.10, extended to
floor returns); hit cells rise. A cell changes at most once per frame in each direction, and a
hit wins over a pass-through in the same frame. Cells no ray crosses are left alone, so an
obstacle that drops into the camera's blind zone (< 0.8 m) or out of its field of view stays.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.mapping.grid import OCCUPANCY_GRID, PLANNING_GRID, CellState, GridSpec
from robot_core.perception.plane import Plane

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class MappingConfig:
    """Grids, height band and log-odds model. Log-odds are natural-log odds."""

    occupancy: GridSpec = OCCUPANCY_GRID
    planning: GridSpec = PLANNING_GRID
    inscribed_radius_m: float = 0.28
    """Lethal distance around an obstacle (Nav2's inscribed radius): the feet's reach from the
    body centre — a corner coxa at |(0.12, 0.06)| m plus the 0.15 m stance radius along its 45°
    mount is 0.28 m (``BodyGeometry`` + ``StanceConfig``; a test checks the two agree)."""
    inflation_radius_m: float = 0.6
    """Beyond the inscribed radius a cost decays with distance up to this radius (Nav2's)."""
    cost_scaling_per_m: float = 5.0
    """Decay rate of that cost (Nav2's ``cost_scaling_factor``)."""
    shadow_depth_m: float = 0.5
    """How far behind a seen obstacle, along the camera's ray through it, unknown cells count
    as its unseen far side (lethal) until a ray sees them."""
    min_obstacle_height_m: float = 0.04
    max_obstacle_height_m: float = 0.40
    floor_tolerance_m: float = 0.03
    log_odds_hit: float = 0.9
    log_odds_free: float = -0.7
    log_odds_min: float = -2.0
    log_odds_max: float = 2.0
    occupied_threshold: float = 0.5
    free_threshold: float = -0.5

    def __post_init__(self) -> None:
        occ, plan = self.occupancy, self.planning
        factor = plan.resolution_m / occ.resolution_m
        if abs(factor - round(factor)) > 1e-9 or round(factor) < 1:
            raise ConfigError("mapping: planning resolution must be a whole multiple of the map's")
        if abs(plan.size_cells * plan.resolution_m - occ.size_cells * occ.resolution_m) > 1e-9:
            raise ConfigError("mapping: the two grids must cover the same area")
        if not 0 < self.inscribed_radius_m <= self.inflation_radius_m:
            raise ConfigError("mapping: need 0 < inscribed_radius_m <= inflation_radius_m")
        if self.cost_scaling_per_m <= 0 or self.shadow_depth_m < 0:
            raise ConfigError("mapping: need cost_scaling_per_m > 0 and shadow_depth_m >= 0")
        if not 0 <= self.floor_tolerance_m < self.min_obstacle_height_m:
            raise ConfigError("mapping: need 0 <= floor_tolerance_m < min_obstacle_height_m")
        if self.max_obstacle_height_m <= self.min_obstacle_height_m:
            raise ConfigError("mapping: max_obstacle_height_m must exceed min_obstacle_height_m")
        if not (self.log_odds_hit > 0 > self.log_odds_free):
            raise ConfigError("mapping: need log_odds_hit > 0 > log_odds_free")
        if not (
            self.log_odds_min
            <= self.free_threshold
            < 0
            < self.occupied_threshold
            <= self.log_odds_max
        ):
            raise ConfigError("mapping: need min <= free_threshold < 0 < occupied_threshold <= max")

    @property
    def downsample_factor(self) -> int:
        return round(self.planning.resolution_m / self.occupancy.resolution_m)


@dataclass(frozen=True)
class IntegrationStats:
    """What one frame did to the map."""

    points: int
    hits: int
    floor_returns: int
    hit_cells: int
    cleared_cells: int


_SHIFT = 4  # fixed-point bits of the ray end points handed to OpenCV (1/16 cell)


def trace_rays(mask: npt.NDArray[np.uint8], origin_cell: FloatArray, end_cells: FloatArray) -> None:
    """Set to 1 every cell of ``mask[ix, iy]`` on the segments origin → each end (both included).

    ``origin_cell`` (2,) and ``end_cells`` (K, 2) are continuous cell coordinates (cell
    (i, j) spans [i, i+1) × [j, j+1)). Segments are 8-connected Bresenham lines at 1/16-cell
    precision, drawn by OpenCV in one call and clipped to the grid.
    """
    if end_cells.shape[0] == 0:
        return
    scale = float(1 << _SHIFT)
    segs = np.empty((end_cells.shape[0], 2, 2), dtype=np.int32)
    # OpenCV points are (column, row) = (iy, ix) with pixel centres on integers.
    segs[:, 0, :] = np.round((origin_cell[::-1] - 0.5) * scale)
    segs[:, 1, :] = np.round((end_cells[:, ::-1] - 0.5) * scale)
    cv2.polylines(mask, list(segs), False, 1, lineType=cv2.LINE_8, shift=_SHIFT)


def trace_segments(mask: npt.NDArray[np.uint8], starts: FloatArray, ends: FloatArray) -> None:
    """Like :func:`trace_rays` with one start (K, 2) per segment."""
    if starts.shape[0] == 0:
        return
    scale = float(1 << _SHIFT)
    segs = np.empty((starts.shape[0], 2, 2), dtype=np.int32)
    segs[:, 0, :] = np.round((starts[:, ::-1] - 0.5) * scale)
    segs[:, 1, :] = np.round((ends[:, ::-1] - 0.5) * scale)
    cv2.polylines(mask, list(segs), False, 1, lineType=cv2.LINE_8, shift=_SHIFT)


class OccupancyMap:
    """A 400 × 400 log-odds grid (``log_odds[ix, iy]``, 0 = unknown) that frames update."""

    def __init__(self, cfg: MappingConfig | None = None) -> None:
        self.cfg = cfg if cfg is not None else MappingConfig()
        self.grid = self.cfg.occupancy
        self.log_odds = np.zeros(self.grid.shape, dtype=np.float32)
        self.shadow = np.zeros(self.grid.shape, dtype=bool)
        """Cells behind a hit along the camera's ray (its unseen far side), until a ray
        crosses them."""

    def reset(self) -> None:
        self.log_odds[:] = 0.0
        self.shadow[:] = False

    def states(self) -> npt.NDArray[np.uint8]:
        """Per cell: :class:`CellState` FREE, OCCUPIED or UNKNOWN."""
        out = np.full(self.grid.shape, CellState.UNKNOWN, dtype=np.uint8)
        out[self.log_odds >= self.cfg.occupied_threshold] = CellState.OCCUPIED
        out[self.log_odds <= self.cfg.free_threshold] = CellState.FREE
        return out

    def occupied(self) -> npt.NDArray[np.bool_]:
        return np.asarray(self.log_odds >= self.cfg.occupied_threshold)

    def classify(
        self, points_world: FloatArray, floor_world: Plane, clear_below_m: float = np.inf
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """World xy (N, 2) of the hits, of the floor returns, and of the hits no higher than
        ``clear_below_m`` above the floor (whose rays may clear cells), among points (N, 3)."""
        pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
        with np.errstate(invalid="ignore", over="ignore"):
            h = floor_world.signed_distance(pts)  # NaN/inf in a coordinate makes h non-finite
        finite = np.isfinite(h)
        if not finite.all():
            pts, h = pts[finite], h[finite]
        cfg = self.cfg
        hit = (h >= cfg.min_obstacle_height_m) & (h <= cfg.max_obstacle_height_m)
        floor = np.abs(h) <= cfg.floor_tolerance_m
        n_xy = floor_world.normal[:2]
        hits_xy = pts[hit, :2] - h[hit, None] * n_xy  # projected onto the floor (Fig. 3.8)
        low = h[hit] <= clear_below_m
        return hits_xy, pts[floor, :2], hits_xy[low]

    def integrate(
        self,
        points_world: FloatArray,
        sensor_origin_world: FloatArray,
        floor_world: Plane,
    ) -> IntegrationStats:
        """Update the map with one frame's points (N, 3), world frame, metres.

        ``sensor_origin_world`` (3,) is the camera's optical centre; ``floor_world`` the floor
        plane in the world frame (normal up). Non-finite points are ignored.
        """
        origin = np.asarray(sensor_origin_world, dtype=np.float64)
        # A ray that climbs above the camera passes over obstacles lower than its height there:
        # only rays that stay at or below the camera's height clear cells (thesis Fig. 3.10,
        # which clears along every ray, wrongly empties a low box under a ray to a high wall).
        sensor_height = float(floor_world.signed_distance(origin[None, :])[0])
        hits_xy, floor_xy, clearing_xy = self.classify(points_world, floor_world, sensor_height)
        return self.integrate_xy(hits_xy, floor_xy, origin[:2], clearing_xy)

    def integrate_xy(
        self,
        hits_xy: FloatArray,
        free_xy: FloatArray,
        origin_xy: FloatArray,
        clearing_hits_xy: FloatArray | None = None,
    ) -> IntegrationStats:
        """Update with hit points and free (floor) points (N, 2) seen from ``origin_xy``.

        Rays run to every floor return and to the hits in ``clearing_hits_xy`` (default: all
        hits) and clear the cells they cross."""
        grid, cfg = self.grid, self.cfg
        size = grid.size_cells
        hit_mask = np.zeros(size * size, dtype=bool)
        cells, inside = grid.world_to_cell(hits_xy)
        hit_mask[grid.flat_index(cells[inside])] = True
        end_mask = np.zeros(size * size, dtype=bool)
        fcells, finside = grid.world_to_cell(free_xy)
        end_mask[grid.flat_index(fcells[finside])] = True
        hit_flat = np.flatnonzero(hit_mask)
        free_end_flat = np.flatnonzero(end_mask)
        if clearing_hits_xy is None:
            clearing_flat = hit_flat
        else:
            ccells, cinside = grid.world_to_cell(clearing_hits_xy)
            clearing_flat = np.unique(grid.flat_index(ccells[cinside]))
        # One ray to the centre of each distinct end cell, not one per point.
        ends_flat = np.concatenate([clearing_flat, free_end_flat])
        ends = np.stack([ends_flat // size, ends_flat % size], axis=1).astype(np.float64) + 0.5
        origin = (np.asarray(origin_xy, dtype=np.float64) - grid.min_m) / grid.resolution_m
        rays = np.zeros(grid.shape, dtype=np.uint8)
        trace_rays(rays, origin, ends)
        free_mask = rays.reshape(-1).astype(bool)
        free_mask[free_end_flat] = True
        free_mask &= ~hit_mask
        self._cast_shadows(hit_flat, origin, free_mask)
        lo = self.log_odds.reshape(-1)
        lo[free_mask] += cfg.log_odds_free
        lo[hit_mask] += cfg.log_odds_hit
        np.clip(lo, cfg.log_odds_min, cfg.log_odds_max, out=lo)
        return IntegrationStats(
            points=int(hits_xy.shape[0] + free_xy.shape[0]),
            hits=int(hits_xy.shape[0]),
            floor_returns=int(free_xy.shape[0]),
            hit_cells=int(hit_flat.size),
            cleared_cells=int(free_mask.sum()),
        )

    def _cast_shadows(
        self, hit_flat: npt.NDArray[np.int64], origin_cell: FloatArray, seen: npt.NDArray[np.bool_]
    ) -> None:
        """Cells a ray crossed lose their shadow; each hit casts one ``shadow_depth_m`` long
        behind it, away from the sensor (thesis 3.10's unseen far side, drawn as a shadow)."""
        shadow = self.shadow.reshape(-1)
        shadow[seen] = False
        depth_cells = self.cfg.shadow_depth_m / self.grid.resolution_m
        if hit_flat.size == 0 or depth_cells <= 0:
            return
        size = self.grid.size_cells
        hits = np.stack([hit_flat // size, hit_flat % size], axis=1).astype(np.float64) + 0.5
        away = hits - origin_cell[None, :]
        norm = np.linalg.norm(away, axis=1)
        ok = norm > 1e-9
        hits, away, norm = hits[ok], away[ok], norm[ok]
        ends = hits + away / norm[:, None] * depth_cells
        cast = np.zeros(self.grid.shape, dtype=np.uint8)
        trace_segments(cast, hits, ends)
        shadow |= cast.reshape(-1).astype(bool) & ~seen
