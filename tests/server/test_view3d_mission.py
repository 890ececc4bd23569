"""The 3D view draws a mission as the page's map does: numbered markers joined by the route."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from hexapod.server.view3d_world import (
    WAYPOINT_RGB,
    WorldDrawing,
    mission_markers,
    mission_route,
)
from robot_core.messages import NavStatus

WAYPOINTS = ((1.0, 0.0), (1.0, 1.0), (0.0, 1.0))


class RecordingScene:
    """Records the scene calls WorldDrawing makes; the nodes alive by name."""

    def __init__(self) -> None:
        self.nodes: dict[str, dict[str, Any]] = {}
        self.calls = 0

    def __getattr__(self, method: str) -> Any:
        if not method.startswith("add_"):
            raise AttributeError(method)

        def add(name: str, *args: Any, **kwargs: Any) -> None:
            self.calls += 1
            self.nodes[name] = {"kind": method[4:], "args": args, **kwargs}

        return add

    def remove_by_name(self, name: str) -> None:
        for node in [n for n in self.nodes if n == name or n.startswith(name + "/")]:
            del self.nodes[node]


def _nav(index: int, loop: bool = False, seq: int = 1) -> NavStatus:
    return NavStatus(
        robot_id="hexapod", status="following", seq=seq, mission_waypoints_xy_m=WAYPOINTS,
        mission_index=index, mission_loop=loop,
    )  # fmt: skip


def test_markers_are_numbered_from_one_and_coloured_by_progress() -> None:
    markers = mission_markers(_nav(1))
    assert [(m.number, m.xy_m, m.state) for m in markers] == [
        (1, (1.0, 0.0), "visited"),
        (2, (1.0, 1.0), "current"),
        (3, (0.0, 1.0), "ahead"),
    ]
    assert {m.state for m in mission_markers(_nav(3))} == {"visited"}  # complete
    assert mission_markers(NavStatus(robot_id="hexapod", status="idle")) == []  # no mission


def test_the_route_closes_only_on_a_looping_mission() -> None:
    assert mission_route(_nav(0)) == list(WAYPOINTS)
    assert mission_route(_nav(0, loop=True)) == [*WAYPOINTS, WAYPOINTS[0]]


def test_the_view_draws_markers_labels_and_route_and_clears_them_when_the_mission_ends() -> None:
    scene = RecordingScene()
    drawing = WorldDrawing(SimpleNamespace(scene=scene))  # type: ignore[arg-type]
    drawing._draw_nav(_nav(0))
    labels = {n: v for n, v in scene.nodes.items() if v["kind"] == "label"}
    assert sorted(v["args"][0] for v in labels.values()) == ["1", "2", "3"]
    spheres = {n: v for n, v in scene.nodes.items() if n.startswith("/world/mission/waypoint_")
               and v["kind"] == "icosphere"}  # fmt: skip
    assert len(spheres) == 3
    assert spheres["/world/mission/waypoint_1"]["color"] == WAYPOINT_RGB["current"]
    assert spheres["/world/mission/waypoint_1"]["position"][:2] == pytest.approx((1.0, 0.0))
    route = scene.nodes["/world/mission/route"]
    assert route["kind"] == "line_segments" and len(route["args"][0]) == 2  # 3 points, open

    drawing._draw_nav(_nav(1, seq=2))  # the robot reached waypoint 1
    assert scene.nodes["/world/mission/waypoint_1"]["color"] == WAYPOINT_RGB["visited"]
    assert scene.nodes["/world/mission/waypoint_2"]["color"] == WAYPOINT_RGB["current"]

    calls = scene.calls
    drawing._draw_nav(_nav(1, seq=3))  # a new status, the same mission progress
    assert scene.calls - calls <= 3  # path and trail only; the markers are not redrawn

    # The mission was cancelled:
    drawing._draw_nav(NavStatus(robot_id="hexapod", status="idle", seq=4))
    assert not [n for n in scene.nodes if n.startswith("/world/mission")]
