"""Mode 5 over REST only: robot-core (sim, open floor, depth camera) and the server as processes.

Drops a box, waits for the map to show it, sets a goal, checks that goals outside the map or
inside the box are refused with robot-core's reason while the goal is kept, walks to the goal
and checks the simulator's ground truth, then removes the box.
"""

from __future__ import annotations

import base64
import math
import zlib
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from tests.processes import Stack, running_stack, wait_for

pytestmark = pytest.mark.processes

# The open floor ("empty", like the planning-open scenario): in the walled room the unseen
# far side of each wall and box is assumed blocked, so few goals are accepted from the start.
GOAL = (1.2, -0.4)
BOX = (1.2, 0.45)
ROBOT_TIMEOUT_S = 40.0


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs"), scene="empty") as started:
        yield started


def _json(stack: Stack, path: str) -> dict[str, Any] | None:
    response = stack.get(path)
    return response.json() if response.status_code == 200 else None


def _occupied_at(stack: Stack, x: float, y: float, radius_m: float = 0.2) -> bool:
    """Whether the map has an occupied cell within ``radius_m`` of (x, y)."""
    body = _json(stack, "map")
    if body is None:
        return False
    occ = body["occupancy"]
    raw = base64.b64decode(occ["data_b64"])
    if occ["compression"] == "zlib":
        raw = zlib.decompress(raw)
    grid = np.frombuffer(raw, dtype=np.dtype(occ["dtype"])).reshape(occ["shape"])
    res, lo = occ["resolution_m"], body["grid_min_m"]
    ix, iy = np.nonzero(grid == 1)  # CellState.OCCUPIED
    if ix.size == 0:
        return False
    d = np.hypot(lo + (ix + 0.5) * res - x, lo + (iy + 0.5) * res - y)
    return bool(d.min() <= radius_m)


def _box_names(stack: Stack) -> set[str]:
    scene = _json(stack, "scene")
    return {b["name"] for b in scene["boxes"]} if scene else set()


def test_mode5_goal_refusals_walk_and_boxes_over_rest(stack: Stack) -> None:
    assert stack.post("mode", {"mode": 5}).status_code == 202
    wait_for(lambda: (s := stack.state()) and s["mode"] == 5, 5.0, "mode 5")

    # A box dropped via REST shows up in the scene and, once the camera saw it, in the map.
    added = stack.post(
        "sim/boxes", {"name": "probe", "x_m": BOX[0], "y_m": BOX[1], "height_m": 0.3}
    )
    assert added.status_code == 200, added.text
    assert added.json()["name"] == "probe"
    wait_for(lambda: "probe" in _box_names(stack), 5.0, "the box in the scene")
    taken = stack.post("sim/boxes", {"name": "probe", "x_m": 0.0, "y_m": 1.5, "height_m": 0.2})
    assert taken.status_code == 422 and "probe" in taken.json()["detail"], taken.text
    wait_for(lambda: _occupied_at(stack, *BOX), 20.0, "the box in the map", poll_s=0.3)

    accepted = stack.post("goal", {"x_m": GOAL[0], "y_m": GOAL[1]})
    assert accepted.status_code == 200, accepted.text
    wait_for(lambda: (n := _json(stack, "nav")) and n["goal_xy_m"] == list(GOAL), 5.0, "the goal")

    outside = stack.post("goal", {"x_m": 50.0, "y_m": 0.0})
    assert outside.status_code == 422 and "outside the map" in outside.json()["detail"]
    inside = stack.post("goal", {"x_m": BOX[0], "y_m": BOX[1]})
    assert inside.status_code == 422 and "inside an obstacle" in inside.json()["detail"]
    nav = _json(stack, "nav")
    assert nav is not None and nav["goal_xy_m"] == list(GOAL), "the refused goals kept the goal"

    start = stack.state()
    assert start is not None
    t0 = start["stamp_s"]

    def reached() -> dict[str, Any] | None:
        state = stack.state()
        assert state is not None and state["stamp_s"] - t0 < ROBOT_TIMEOUT_S, "goal not reached"
        nav = _json(stack, "nav")
        return nav if nav and nav["status"] == "goal reached" else None

    final = wait_for(reached, 3 * ROBOT_TIMEOUT_S, "goal reached", poll_s=0.25)
    assert final["replans"] >= 1 and len(final["trail_xy_m"]) >= 10  # trail: every 5 cm
    truth = wait_for(stack.state, 2.0, "state")["pose_truth"]
    error = math.dist((truth["x_m"], truth["y_m"]), GOAL)
    assert error <= 0.2, f"ground truth {truth['x_m']:.2f}, {truth['y_m']:.2f}: {error:.2f} m off"

    removed = stack.delete("sim/boxes/probe")
    assert removed.status_code == 200, removed.text
    wait_for(lambda: "probe" not in _box_names(stack), 5.0, "the box gone from the scene")
    unknown = stack.delete("sim/boxes/probe")
    assert unknown.status_code == 422 and "probe" in unknown.json()["detail"]
    assert stack.delete("goal").status_code == 200
    wait_for(lambda: (n := _json(stack, "nav")) and n["goal_xy_m"] is None, 5.0, "no goal")
    assert (
        stack.http.post(f"{stack.url}/api/robots/ghost/goal", json={"x_m": 1, "y_m": 0}).status_code
        == 404
    )
