"""World ↔ cell transforms of both grids, and the planning map's margin (Fig. 3.9)."""

from __future__ import annotations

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


def test_one_cell_obstacle_becomes_a_seven_by_seven_block():
    occ = OccupancyMap()
    occ.log_odds[101, 60] = 2.0  # one fine cell → planning cell (50, 30)
    plan = planning_map(occ, MappingConfig(margin_cells=3, unseen_depth_cells=0))  # Fig. 3.9
    assert plan.shape == (200, 200) and plan.dtype == np.uint8
    assert plan[50, 30] == PlanCell.OBSTACLE
    blocked = is_blocked(plan)
    assert blocked.sum() == 49
    assert blocked[47:54, 27:34].all()
    assert not blocked[46, 30] and not blocked[54, 30] and not blocked[50, 26]
    assert plan[0, 0] == PlanCell.UNKNOWN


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
    plan = planning_map(occ, MappingConfig(margin_cells=0, unseen_depth_cells=0))
    assert plan[5, 5] == PlanCell.FREE
    assert plan[10, 10] == PlanCell.OBSTACLE
    assert plan[7, 7] == PlanCell.UNKNOWN


def test_unknown_cells_behind_an_obstacle_are_assumed_blocked_until_seen_free():
    occ = OccupancyMap()
    occ.log_odds[100:102, 60:62] = 2.0  # obstacle at planning cell (50, 30)
    occ.log_odds[80:100, 40:80] = -2.0  # seen free floor in front of it (planning rows 40–49)
    cfg = MappingConfig(margin_cells=0, unseen_depth_cells=2)
    plan = planning_map(occ, cfg)
    blocked = is_blocked(plan)
    assert plan[50, 30] == PlanCell.OBSTACLE
    # Its unseen far side (unknown) is blocked two cells deep, the seen floor stays free.
    assert blocked[51, 30] and blocked[52, 30] and not blocked[53, 30]
    assert plan[49, 30] == PlanCell.FREE and not blocked[48, 30]
    # Once a ray sees the far side free, it opens.
    occ.log_odds[102:106, 60:62] = -2.0
    assert not is_blocked(planning_map(occ, cfg))[51, 30]
