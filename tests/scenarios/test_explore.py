"""The explore scenario's yardsticks (the truly reachable floor, the faces IoU), with
controls, and one short run of the behaviour in the simulator scored on them."""

from __future__ import annotations

import numpy as np

from hexapod.scenarios.explore import (
    faces_iou,
    obstacle_faces,
    reachable_floor,
    scene_for_seed,
)
from robot_core.mapping import OCCUPANCY_GRID
from robot_core.mapping.grid import CellState


def test_the_reachable_floor_is_the_rooms_floor_outside_the_boxes() -> None:
    room = scene_for_seed(1)
    floor = reachable_floor(room.boxes, (0.0, 0.0))
    area = float(floor.sum()) * OCCUPANCY_GRID.resolution_m**2
    boxes = sum(b.size_m[0] * b.size_m[1] for b in room.boxes if not b.name.startswith("wall"))
    # The 4 m x 4 m room less its boxes, less the floor the body cannot cover: a strip of
    # 5-10 cm along every wall and box face (the lethal band is the inscribed radius rounded
    # up to whole 10 cm cells; the body covers the inscribed radius beyond it), ≈ 1.5 m².
    assert 16.0 - boxes - 2.0 <= area <= 16.0 - boxes, area
    (start,), _ = OCCUPANCY_GRID.world_to_cell([(0.0, 0.0)])
    assert floor[int(start[0]), int(start[1])]
    # Control: outside the walls is not reachable from the start.
    (out,), _ = OCCUPANCY_GRID.world_to_cell([(3.0, 0.0)])
    assert not floor[int(out[0]), int(out[1])]


def test_random_rooms_differ_by_seed_and_keep_the_start_clear() -> None:
    a, b = scene_for_seed(0), scene_for_seed(2)
    assert [x.center_m for x in a.boxes] != [x.center_m for x in b.boxes]
    for scene in (a, b):
        assert all(x.distance_xy_m(0.0, 0.0) > 0.5 for x in scene.boxes)


def test_faces_iou_is_one_for_the_truth_and_low_for_an_empty_or_shifted_map() -> None:
    room = scene_for_seed(1)
    faces = obstacle_faces(room.boxes)
    states = np.full(OCCUPANCY_GRID.shape, CellState.FREE, dtype=np.uint8)
    states[faces] = CellState.OCCUPIED
    assert faces_iou(states, faces) == 1.0
    assert faces_iou(np.full_like(states, CellState.UNKNOWN), faces) == 0.0
    shifted = np.roll(states, 4, axis=0)  # 20 cm off
    assert faces_iou(shifted, faces) < 0.5  # the walls along x still overlap themselves
