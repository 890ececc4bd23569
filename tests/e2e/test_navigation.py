"""Mode 5 through the client only: robot-core (sim, open floor, depth camera) and the server as
processes.

Drops a box, waits for the map to show it, sets a goal, checks that goals outside the map or
inside the box are refused with robot-core's reason while the goal is kept, walks to the goal
and checks the simulator's ground truth, then removes the box.
"""

from __future__ import annotations

import base64
import math
import zlib

import numpy as np
import pytest

from hexapod.client import GoalOutcome, Refused, Robot, ServerError
from tests.processes import wait_for

pytestmark = [pytest.mark.processes, pytest.mark.hexapod(scene="empty")]

# The open floor ("empty", like the planning-open scenario): in the walled room the unseen
# far side of each wall and box is assumed blocked, so few goals are accepted from the start.
GOAL = (1.2, -0.4)
BOX = (1.2, 0.45)
ROBOT_TIMEOUT_S = 40.0


def _occupied_near(
    robot: Robot, x: float, y: float, radius_m: float = 0.2
) -> tuple[float, float] | None:
    """The centre of the map's occupied cell nearest (x, y) if it lies within ``radius_m``."""
    try:
        body = robot.transport.get(robot.path("map"))
    except ServerError:  # 503 before the first map
        return None
    occ = body["occupancy"]
    raw = base64.b64decode(occ["data_b64"])
    if occ["compression"] == "zlib":
        raw = zlib.decompress(raw)
    grid = np.frombuffer(raw, dtype=np.dtype(occ["dtype"])).reshape(occ["shape"])
    res, lo = occ["resolution_m"], body["grid_min_m"]
    ix, iy = np.nonzero(grid == 1)  # CellState.OCCUPIED
    if ix.size == 0:
        return None
    cx, cy = lo + (ix + 0.5) * res, lo + (iy + 0.5) * res
    d = np.hypot(cx - x, cy - y)
    k = int(np.argmin(d))
    return (float(cx[k]), float(cy[k])) if d[k] <= radius_m else None


def _box_names(robot: Robot) -> set[str]:
    return {b.name for b in robot.sim.scene().boxes}


def test_mode5_goal_refusals_walk_and_boxes(robot: Robot) -> None:
    robot.mode(5)
    # A box dropped via the API shows up in the scene and, once the camera saw it, in the map.
    assert robot.sim.drop_box(*BOX, height_m=0.3, name="probe") == "probe"
    wait_for(lambda: "probe" in _box_names(robot), 5.0, "the box in the scene")
    with pytest.raises(Refused, match="probe"):
        robot.sim.drop_box(0.0, 1.5, height_m=0.2, name="probe")
    seen = wait_for(lambda: _occupied_near(robot, *BOX), 20.0, "the box in the map", poll_s=0.3)

    goal = robot.goal(*GOAL)
    with pytest.raises(Refused, match="outside the map"):
        robot.goal(50.0, 0.0)
    # Refused only inside what the map has seen occupied (the box's seen face), not in its
    # margin or its unseen far side (issue 13): a cell the camera saw on the box.
    with pytest.raises(Refused, match="inside an obstacle the map has seen"):
        robot.goal(*seen)

    result = goal.wait(timeout_s=ROBOT_TIMEOUT_S)  # the refused goals kept the goal
    assert result.outcome is GoalOutcome.REACHED, result.reason
    assert result.nav is not None
    assert result.nav.replans >= 1 and len(result.nav.trail_xy_m) >= 10  # trail: every 5 cm
    truth = robot.state().pose_truth
    assert truth is not None
    error = math.dist((truth.x_m, truth.y_m), GOAL)
    assert error <= 0.2, f"ground truth {truth.x_m:.2f}, {truth.y_m:.2f}: {error:.2f} m off"

    robot.sim.remove_box("probe")
    wait_for(lambda: "probe" not in _box_names(robot), 5.0, "the box gone from the scene")
    with pytest.raises(Refused, match="probe"):
        robot.sim.remove_box("probe")
    robot.cancel_goal()
    robot.wait_for(lambda s: robot.nav().goal_xy_m is None, 5.0, "no goal")
