"""Log-odds occupancy: height band, ray clearing (Fig. 3.10), three states, the blind zone."""

from __future__ import annotations

import numpy as np

from robot_core.mapping import OCCUPANCY_GRID, CellState, MappingConfig, OccupancyMap, trace_rays
from robot_core.perception import Plane

FLOOR = Plane.horizontal(0.0)
ORIGIN = np.array([0.0, 0.0, 0.14])


def cell(x: float, y: float) -> tuple[int, int]:
    c, _ = OCCUPANCY_GRID.world_to_cell([[x, y]])
    return int(c[0, 0]), int(c[0, 1])


def column(x: float, y: float, heights=(0.05, 0.1, 0.2, 0.3)) -> np.ndarray:
    return np.array([[x, y, h] for h in heights])


def test_starts_unknown_and_gets_all_three_states():
    occ = OccupancyMap()
    assert (occ.states() == CellState.UNKNOWN).all()
    occ.integrate(column(2.02, 0.02), ORIGIN, FLOOR)
    states = occ.states()
    assert states[cell(2.02, 0.02)] == CellState.OCCUPIED
    assert states[cell(1.0, 0.0)] == CellState.FREE  # on the ray to the hit
    assert states[cell(1.0, 1.0)] == CellState.UNKNOWN  # no ray crossed it
    assert states[cell(2.5, 0.0)] == CellState.UNKNOWN  # behind the hit


def test_height_band_decides_what_is_an_obstacle():
    occ = OccupancyMap(MappingConfig(min_obstacle_height_m=0.04, max_obstacle_height_m=0.4))
    pts = np.array(
        [
            [1.52, 0.52, 0.02],  # floor return: free
            [1.52, -0.48, 0.1],  # obstacle
            [1.52, 1.02, 0.6],  # above the band (robot walks under): ignored
            [1.52, -1.02, -0.2],  # below the floor: ignored
        ]
    )
    stats = occ.integrate(pts, ORIGIN, FLOOR)
    assert (stats.hits, stats.floor_returns) == (1, 1)
    s = occ.states()
    assert s[cell(1.52, 0.52)] == CellState.FREE
    assert s[cell(1.52, -0.48)] == CellState.OCCUPIED
    assert s[cell(1.52, 1.02)] == CellState.UNKNOWN
    assert s[cell(1.52, -1.02)] == CellState.UNKNOWN


def test_a_tilted_floor_changes_the_band():
    tilted = Plane.horizontal(0.0).transformed(np.eye(3), np.array([0.0, 0.0, 0.1]))
    occ = OccupancyMap()
    stats = occ.integrate(np.array([[1.5, 0.0, 0.12]]), ORIGIN, tilted)  # 2 cm above that floor
    assert (stats.hits, stats.floor_returns) == (0, 1)


def test_a_ray_through_an_old_obstacle_clears_it():
    """Fig. 3.10: the box moved away; rays to what is seen behind it now pass through it."""
    occ = OccupancyMap()
    for _ in range(5):
        occ.integrate(column(1.52, 0.02), ORIGIN, FLOOR)
    assert occ.states()[cell(1.52, 0.02)] == CellState.OCCUPIED
    wall_behind = np.vstack([column(3.02, 0.025 + 0.05 * k) for k in range(-4, 5)])
    # Saturated at +2.0, each frame's ray takes 0.7 off: occupied, occupied, unknown, free.
    seen = []
    for _ in range(4):
        occ.integrate(wall_behind, ORIGIN, FLOOR)
        seen.append(CellState(occ.states()[cell(1.52, 0.02)]))
    assert seen == [CellState.OCCUPIED, CellState.OCCUPIED, CellState.UNKNOWN, CellState.FREE]
    s = occ.states()
    assert s[cell(3.02, 0.02)] == CellState.OCCUPIED


def test_only_rays_clear_obstacles_that_left_the_view_stay():
    """Thesis 5.1 cornering: an obstacle now in the blind zone or beside the view is kept."""
    occ = OccupancyMap()
    occ.integrate(column(1.22, 0.62), ORIGIN, FLOOR)  # seen earlier
    before = occ.log_odds.copy()
    # Next frames see only floor straight ahead, far from it: no ray crosses its cell.
    floor_ahead = np.array([[x, y, 0.0] for x in np.arange(0.9, 3.0, 0.05) for y in (-0.1, 0.0)])
    for _ in range(10):
        occ.integrate(floor_ahead, ORIGIN, FLOOR)
    assert occ.log_odds[cell(1.22, 0.62)] == before[cell(1.22, 0.62)]
    assert occ.states()[cell(1.22, 0.62)] == CellState.OCCUPIED


def test_hit_wins_over_a_pass_through_in_the_same_frame_and_values_clamp():
    cfg = MappingConfig()
    occ = OccupancyMap(cfg)
    pts = np.vstack([column(1.02, 0.02), column(2.02, 0.02)])  # the far ray crosses the near hit
    for _ in range(20):
        occ.integrate(pts, ORIGIN, FLOOR)
    assert occ.log_odds[cell(1.02, 0.02)] == cfg.log_odds_max
    assert occ.log_odds.min() == cfg.log_odds_min


def test_bad_points_are_ignored():
    occ = OccupancyMap()
    pts = np.array([[np.nan, 0, 0.1], [np.inf, 1, 0.1], [1.0, -np.inf, 0.1], [50.0, 0.0, 0.1]])
    stats = occ.integrate(pts, ORIGIN, FLOOR)
    assert stats.hit_cells == 0 and (occ.log_odds == 0).all()
    occ.integrate(np.empty((0, 3)), ORIGIN, FLOOR)
    assert (occ.log_odds == 0).all()


def test_traced_rays_are_connected_and_include_both_ends():
    mask = np.zeros((40, 40), dtype=np.uint8)
    trace_rays(mask, np.array([5.5, 5.5]), np.array([[30.5, 17.5], [5.5, 35.5]]))
    assert mask[5, 5] and mask[30, 17] and mask[5, 35]
    assert mask[5, 5:36].all()  # an axis-aligned ray covers every cell on it
    xs, ys = np.nonzero(mask[:, :])
    diag = [(x, y) for x, y in zip(xs, ys, strict=True) if y < 18 and x > 5]
    assert len(diag) >= 25  # ≥ one cell per column of the 25-cell-long diagonal ray


def test_a_ray_climbing_above_the_camera_does_not_clear_a_low_box_under_it():
    from robot_core.perception.plane import Plane

    occ = OccupancyMap()
    floor = Plane.horizontal(0.0)
    camera = np.array([0.0, 0.0, 0.15])
    box_face = np.array([[1.0, 0.0, 0.10]])  # a 0.2 m box's front face, below the camera
    wall_high = np.array([[2.0, 0.0, 0.35]])  # a wall behind it, seen above the box
    occ.integrate(box_face, camera, floor)
    occ.integrate(box_face, camera, floor)
    cell, _ = occ.grid.world_to_cell([[1.0, 0.0]])
    before = occ.log_odds[cell[0, 0], cell[0, 1]]
    for _ in range(5):
        occ.integrate(wall_high, camera, floor)
    assert occ.log_odds[cell[0, 0], cell[0, 1]] == before  # the high ray passed over the box
    # A low ray (to the floor beyond) does clear it, as the thesis's ray removal does.
    for _ in range(5):
        occ.integrate(np.array([[1.5, 0.0, 0.0]]), camera, floor)
    assert occ.log_odds[cell[0, 0], cell[0, 1]] < before
