"""Issue 13 over REST only (real processes, no robot_core imports): goals in a margin, in
unseen space and behind a box, and a looping mission, each checked against the sim's truth."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest

from tests.processes import Stack, running_stack, wait_for

pytestmark = pytest.mark.processes

BOX = (1.6, 0.0)  # a 0.3 m box
TIMEOUT_S = 120.0


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs"), scene="empty") as started:
        yield started


def _nav(stack: Stack) -> dict[str, Any] | None:
    r = stack.get("nav")
    return r.json() if r.status_code == 200 else None


def _truth(stack: Stack) -> tuple[float, float]:
    t = wait_for(stack.state, 2.0, "state")["pose_truth"]
    return (t["x_m"], t["y_m"])


def _go(stack: Stack, goal: tuple[float, float]) -> dict[str, Any]:
    r = stack.post("goal", {"x_m": goal[0], "y_m": goal[1]})
    assert r.status_code == 200, r.text
    wait_for(lambda: (n := _nav(stack)) and n["goal_xy_m"] == list(goal), 5.0, "goal")
    return wait_for(
        lambda: (n := _nav(stack)) and n["status"] in ("goal reached", "no path") and n,
        TIMEOUT_S,
        f"goal {goal} reached",
        poll_s=0.25,
    )


def test_goals_in_margin_unseen_and_behind_a_box_then_a_looping_mission(stack: Stack) -> None:
    assert stack.post("mode", {"mode": 5}).status_code == 202
    added = stack.post("sim/boxes", {"name": "b", "x_m": BOX[0], "y_m": BOX[1], "height_m": 0.3})
    assert added.status_code == 200, added.text

    # In unseen space (behind the robot, never looked at): accepted and reached.
    unseen = (-0.7, 0.4)
    nav = _go(stack, unseen)
    assert nav["status"] == "goal reached", nav
    assert math.dist(_truth(stack), unseen) <= 0.15

    # In the margin in front of the box (0.2 m from its face, lethal: the inscribed radius is
    # 0.28 m): accepted, ends at the nearest free cell within the 0.3 m tolerance.
    margin = (BOX[0] - 0.35, 0.0)
    nav = _go(stack, margin)
    assert nav["status"] == "goal reached", nav["detail"]
    d = math.dist(_truth(stack), margin)
    assert d <= 0.3 + 0.15, d
    if d > 0.15:
        assert nav["detail"].startswith("stopped"), nav["detail"]

    # Behind the box: accepted, reached around it.
    behind = (BOX[0] + 0.6, 0.0)
    nav = _go(stack, behind)
    assert nav["status"] == "goal reached", nav["detail"]
    assert math.dist(_truth(stack), behind) <= 0.15 + 0.3

    # On the box's seen front face (its interior is never seen, so a goal there is accepted
    # with the tolerance): 422 with the reason.
    inside = stack.post("goal", {"x_m": BOX[0] - 0.13, "y_m": BOX[1]})
    assert inside.status_code == 422 and "inside an obstacle" in inside.json()["detail"]

    # A looping mission of two waypoints: visited in order, lap after lap, then cancelled.
    here = _truth(stack)
    wps = [[here[0], here[1] + 0.5], [here[0] - 0.4, here[1] + 0.5]]
    r = stack.post("mission", {"waypoints_xy_m": wps, "loop": True})
    assert r.status_code == 200, r.text
    seen: list[float] = []

    def lap_done() -> dict[str, Any] | None:
        m = stack.get("mission").json()
        if m["visited"] and len(m["visited"]) > len(seen):
            k = m["visited"][-1]
            seen.append(math.dist(_truth(stack), wps[k]))
        return m if m["laps"] >= 1 and len(m["visited"]) >= 3 else None

    m = wait_for(lap_done, 3 * TIMEOUT_S, "a lap of the mission", poll_s=0.2)
    assert m["visited"][:3] == [0, 1, 0] and m["active"], m
    assert max(seen) <= 0.2, seen
    assert stack.delete("mission").status_code == 200
    wait_for(lambda: (n := _nav(stack)) and n["goal_xy_m"] is None, 5.0, "no goal")


def test_map_the_room_walks_from_frontier_to_frontier_until_stopped(stack: Stack) -> None:
    """On the endless floor there is always a frontier: the exploration keeps setting goals
    (each one a frontier, off the tick, in robot-core's own process) until it is stopped."""
    assert stack.post("mode", {"mode": 5}).status_code == 202
    started = stack.post("explore")
    assert started.status_code == 200, started.text
    first = wait_for(
        lambda: (n := _nav(stack)) and n["explore_goals"] >= 1 and n["goal_xy_m"] and n,
        40.0, "a first frontier goal", poll_s=0.25,
    )  # fmt: skip
    wait_for(
        lambda: (n := _nav(stack)) and n["goal_xy_m"] != first["goal_xy_m"] and n,
        60.0, "the next frontier goal", poll_s=0.25,
    )  # fmt: skip
    progress = stack.get("explore").json()
    assert progress["active"] and progress["frontier_goals"] >= 2, progress
    assert progress["frontiers_left"] >= 1 and progress["known_free_m2"] > 1.0, progress
    assert stack.delete("explore").status_code == 200
    stopped = wait_for(lambda: (n := _nav(stack)) and not n["exploring"] and n, 5.0, "stopped")
    assert stopped["goal_xy_m"] is None
