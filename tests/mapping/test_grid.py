"""World ↔ cell transforms of both grids, and the planning map's margin (Fig. 3.9)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from robot_core.errors import ConfigError
from robot_core.mapping import (
    OCCUPANCY_GRID,
    PLANNING_GRID,
    GridSpec,
    MappingConfig,
    OccupancyMap,
    PlanCell,
    inflate,
    is_blocked,
    planning_map,
)

coord = st.floats(-9.999, 9.999, allow_nan=False)


@pytest.mark.parametrize("grid", [OCCUPANCY_GRID, PLANNING_GRID])
@given(x=coord, y=coord)
def test_world_cell_world_round_trip(grid, x, y):
    cells, inside = grid.world_to_cell([[x, y]])
    assert inside.all()
    centre = grid.cell_to_world(cells)[0]
    assert np.all(np.abs(centre - (x, y)) <= grid.resolution_m / 2 + 1e-9)
    again, _ = grid.world_to_cell(centre[None])
    assert (again == cells).all()


@given(ix=st.integers(0, 399), iy=st.integers(0, 399))
def test_cell_world_cell_round_trip_and_nesting(ix, iy):
    centre = OCCUPANCY_GRID.cell_to_world([[ix, iy]])
    cells, inside = OCCUPANCY_GRID.world_to_cell(centre)
    assert inside.all() and tuple(cells[0]) == (ix, iy)
    coarse, _ = PLANNING_GRID.world_to_cell(centre)
    assert tuple(coarse[0]) == (ix // 2, iy // 2)


def test_thesis_grids_are_centred_on_the_start():
    assert OCCUPANCY_GRID.shape == (400, 400) and OCCUPANCY_GRID.resolution_m == 0.05
    assert PLANNING_GRID.shape == (200, 200) and PLANNING_GRID.resolution_m == 0.1
    cells, _ = OCCUPANCY_GRID.world_to_cell([[0.0, 0.0], [0.049, -0.001]])
    assert cells.tolist() == [[200, 200], [200, 199]]
    cells, inside = OCCUPANCY_GRID.world_to_cell([[10.0, 0.0], [np.nan, 0.0], [-10.0, 9.99]])
    assert inside.tolist() == [False, False, True]


def test_mismatched_grids_are_refused():
    with pytest.raises(ConfigError):
        MappingConfig(planning=GridSpec(200, 0.07))
    with pytest.raises(ConfigError):
        MappingConfig(planning=GridSpec(100, 0.1))
    with pytest.raises(ConfigError):
        MappingConfig(min_obstacle_height_m=0.5, max_obstacle_height_m=0.4)


def test_one_cell_obstacle_is_lethal_within_the_inscribed_radius_then_costly():
    occ = OccupancyMap()
    occ.log_odds[101, 60] = 2.0  # one fine cell → planning cell (50, 30)
    plan = planning_map(occ, MappingConfig(shadow_depth_m=0.0))
    assert plan.shape == (200, 200) and plan.dtype == np.uint8
    assert plan[50, 30] == PlanCell.OBSTACLE
    blocked = is_blocked(plan)
    # Lethal: cell centres closer than 0.28 + 0.05 m, a disc (not the old 9 × 9 square).
    assert blocked[47, 30] and blocked[50, 33] and blocked[48, 28] and blocked[53, 31]
    assert not blocked[46, 30] and not blocked[47, 27] and not blocked[53, 33]
    disc = sum(1 for dx in range(-4, 5) for dy in range(-4, 5) if math.hypot(dx, dy) * 0.1 < 0.33)
    assert blocked.sum() == disc
    # Beyond it a cost that falls with distance, none past the inflation radius (0.6 m).
    costs = [int(plan[50, 30 + k]) for k in range(4, 7)]
    assert 0 < costs[-1] < costs[0] < PlanCell.MARGIN and costs == sorted(costs, reverse=True)
    assert plan[50, 37] == PlanCell.UNKNOWN  # 0.7 m: untouched
    assert plan[0, 0] == PlanCell.UNKNOWN


def test_inscribed_radius_is_the_feet_reach_of_the_body_config():
    from robot_core.config import RobotConfig

    cfg = RobotConfig()
    r = cfg.stance.foot_radius_m
    reach = max(
        math.hypot(x + r * math.cos(a), y + r * math.sin(a))
        for (x, y), a in zip(cfg.body.mount_xy_m, cfg.body.mount_yaw_rad, strict=True)
    )
    assert abs(MappingConfig().inscribed_radius_m - reach) < 0.005


def test_a_narrow_passage_the_body_fits_through_stays_open():
    occ = OccupancyMap()
    # Two walls 0.8 m apart (planning rows 40 and 48): the centre line is 0.4 m from each.
    occ.log_odds[80:82, 40:120] = 2.0
    occ.log_odds[96:98, 40:120] = 2.0
    plan = planning_map(occ, MappingConfig(shadow_depth_m=0.0))
    blocked = is_blocked(plan)
    assert not blocked[44, 40]
    assert 0 < plan[44, 40] < PlanCell.MARGIN  # costly, still traversable
    narrow = OccupancyMap()  # control: 0.6 m apart, the centre is 0.3 m from each wall
    narrow.log_odds[80:82, 40:120] = 2.0
    narrow.log_odds[92:94, 40:120] = 2.0
    assert is_blocked(planning_map(narrow, MappingConfig(shadow_depth_m=0.0)))[43, 40]


def test_margin_reaches_three_cells_and_clips_at_the_edge():
    obstacles = np.zeros((200, 200), dtype=bool)
    obstacles[0, 0] = True
    grown = inflate(obstacles, 3)
    assert grown.sum() == 16 and grown[:4, :4].all()
    assert inflate(obstacles, 0).sum() == 1


def test_planning_cells_take_the_worst_of_their_fine_cells():
    occ = OccupancyMap()
    occ.log_odds[10, 10] = -2.0  # free
    occ.log_odds[20, 20] = -2.0
    occ.log_odds[21, 21] = 2.0  # occupied beats free in the same block
    plan = planning_map(occ, MappingConfig(shadow_depth_m=0.0))
    assert plan[5, 5] == PlanCell.FREE
    assert plan[10, 10] == PlanCell.OBSTACLE
    assert plan[17, 17] == PlanCell.UNKNOWN


def test_an_obstacles_far_side_is_a_shadow_along_the_rays_until_seen():
    cfg = MappingConfig(shadow_depth_m=0.5)
    occ = OccupancyMap(cfg)
    # Camera at the origin looks along +x at a small wall 1.5 m ahead (x = 1.5 m, |y| < 0.1 m).
    ys = np.linspace(-0.09, 0.09, 10)
    hits = np.stack([np.full_like(ys, 1.52), ys], axis=1)
    floor = np.stack([np.linspace(0.3, 1.4, 50), np.zeros(50)], axis=1)
    occ.integrate_xy(hits, floor, np.array([0.0, 0.0]))
    plan = planning_map(occ)
    cell = lambda x, y: tuple(int(v) for v in PLANNING_GRID.world_to_cell([[x, y]])[0][0])  # noqa: E731
    assert plan[cell(1.52, 0.0)] == PlanCell.OBSTACLE
    # Behind it, along the rays: assumed obstacle (lethal, but not "seen occupied").
    assert plan[cell(1.85, 0.0)] == PlanCell.MARGIN
    assert occ.shadow[OCCUPANCY_GRID.world_to_cell([[1.85, 0.0]])[0][0][0], 200]
    # Beside it (not behind along any ray) no shadow: a disc would have blocked these.
    assert not occ.shadow[OCCUPANCY_GRID.world_to_cell([[1.55, 0.45]])[0][0][0], 209]
    side = is_blocked(plan)[cell(1.55, 0.5)]
    assert not side
    # Seen over (a floor return behind the wall): the shadow clears along that ray.
    occ.integrate_xy(np.zeros((0, 2)), np.array([[2.2, 0.0]]), np.array([0.0, 0.0]))
    assert not occ.shadow[OCCUPANCY_GRID.world_to_cell([[1.85, 0.0]])[0][0][0], 200]
