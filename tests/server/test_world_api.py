"""Goal, sim-box, map and nav routes in-process, against a stand-in robot on a real Zenoh link.

The stand-in's sink answers every query with ``sink.reply`` (None: never), so these tests
check that the server relays robot-core's verdict: 200, 422 with the reason, 504.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Iterator

import numpy as np
import pytest
from fastapi.testclient import TestClient

from hexapod.server.app import ServerSettings, create_app
from hexapod.server.mapview import FREE_RGBA, OCCUPIED_RGBA, UNKNOWN_RGBA, png, render_map
from hexapod.server.view3d_world import floor_hit
from robot_core import codec, keys
from robot_core.bus.node import RobotNode
from robot_core.bus.session import Endpoints, open_session
from robot_core.messages import (
    ArrayBlob,
    CommandReply,
    GoalCommand,
    MapUpdate,
    NavStatus,
    Refusal,
    SimBoxCommand,
)
from tests.bus.fakes import RecordingSink, make_state
from tests.processes import free_port, wait_for


@pytest.fixture(scope="module")
def endpoint() -> str:
    return f"tcp/127.0.0.1:{free_port()}"


@pytest.fixture(scope="module")
def robot(endpoint: str) -> Iterator[tuple[RobotNode, RecordingSink, object]]:
    session = open_session(Endpoints(listen=(endpoint,)))
    sink = RecordingSink()
    node = RobotNode(session, "hexapod", sink)
    try:
        yield node, sink, session
    finally:
        node.close()
        session.close()


@pytest.fixture(autouse=True)
def _fresh(robot: tuple[RobotNode, RecordingSink, object]) -> None:
    robot[1].commands.clear()
    robot[1].reply = CommandReply(ok=True)


@pytest.fixture(scope="module")
def client(endpoint: str, robot: tuple[RobotNode, RecordingSink, object]) -> Iterator[TestClient]:
    settings = ServerSettings(endpoints=Endpoints(connect=(endpoint,)), viser_port=None)
    with TestClient(create_app(settings)) as test_client:

        def has_state() -> bool:
            robot[0].on_tick(make_state(seq=int(time.time() * 1000)), [])
            return test_client.get("/api/robots/hexapod/state").status_code == 200

        wait_for(has_state, 5.0, "the stand-in robot's state", poll_s=0.05)
        yield test_client


def test_goal_accepted_is_200_and_reaches_the_robot(client: TestClient, robot) -> None:
    response = client.post("/api/robots/hexapod/goal", json={"x_m": 1.5, "y_m": -0.5})
    assert response.status_code == 200, response.text
    (command,) = robot[1].commands
    assert isinstance(command, GoalCommand) and (command.x_m, command.y_m) == (1.5, -0.5)
    assert client.delete("/api/robots/hexapod/goal").status_code == 200
    assert robot[1].commands[-1].cancel is True


def test_refused_goal_is_422_with_robot_cores_reason(client: TestClient, robot) -> None:
    reason = "goal (50.00, 0.00) m is outside the map (±10.0 m around the start)"
    robot[1].reply = CommandReply(ok=False, reason=reason)
    response = client.post("/api/robots/hexapod/goal", json={"x_m": 50, "y_m": 0})
    assert response.status_code == 422 and response.json()["detail"] == reason


def test_goal_refused_while_latched_is_409(client: TestClient, robot) -> None:
    reason = "goal refused: the e-stop is engaged: release it first"
    robot[1].reply = CommandReply(ok=False, reason=reason, refusal=Refusal.ESTOP_LATCHED)
    response = client.post("/api/robots/hexapod/goal", json={"x_m": 1, "y_m": 0})
    assert response.status_code == 409 and response.json()["detail"] == reason


def test_no_answer_is_504(client: TestClient, robot) -> None:
    robot[1].reply = None
    started = time.monotonic()
    response = client.post("/api/robots/hexapod/goal", json={"x_m": 1, "y_m": 0})
    assert response.status_code == 504 and "did not answer" in response.json()["detail"]
    assert time.monotonic() - started < 4.0


def test_boxes_add_and_remove(client: TestClient, robot) -> None:
    added = client.post(
        "/api/robots/hexapod/sim/boxes", json={"x_m": 1, "y_m": 0.5, "height_m": 0.2}
    )
    assert added.status_code == 200, added.text
    name = added.json()["name"]
    (command,) = robot[1].commands
    assert isinstance(command, SimBoxCommand) and command.action == "add" and command.name == name
    assert command.center_m == (1.0, 0.5, 0.1) and command.size_m == (0.3, 0.3, 0.2)
    assert client.delete(f"/api/robots/hexapod/sim/boxes/{name}").status_code == 200
    assert robot[1].commands[-1] == SimBoxCommand(
        action="remove", name=name, stamp_s=robot[1].commands[-1].stamp_s,
        seq=robot[1].commands[-1].seq,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("path", "body", "message"),
    [
        ("goal", {"x_m": 1}, "y_m"),
        ("goal", {"x_m": 1e9, "y_m": 0}, "x_m must be within ±1000"),
        ("sim/boxes", {"x_m": 1, "y_m": 0, "size_m": 9}, "size_m must be within 0.05–2"),
        ("sim/boxes", {"x_m": 1, "y_m": 0, "height_m": 0}, "height_m must be within"),
        ("sim/boxes", {"x_m": 11, "y_m": 0}, "x_m must be within ±10"),
        ("sim/boxes", {"x_m": 1, "y_m": 0, "name": "a b"}, "name must be"),
    ],
)
def test_invalid_bodies_are_422_and_send_nothing(
    client: TestClient, robot, path: str, body: dict, message: str
) -> None:
    response = client.post(f"/api/robots/hexapod/{path}", json=body)
    assert response.status_code == 422 and message in response.json()["detail"], response.text
    time.sleep(0.2)  # absence cannot be awaited
    assert robot[1].commands == []


def test_unknown_robot_is_404(client: TestClient) -> None:
    for method, path in [("post", "goal"), ("delete", "goal"), ("get", "map"), ("get", "nav")]:
        body = {"x_m": 1, "y_m": 0} if method == "post" else None
        assert client.request(method, f"/api/robots/ghost/{path}", json=body).status_code == 404


def _map_update() -> MapUpdate:
    occ = np.full((400, 400), 2, dtype=np.uint8)
    occ[195:215, 190:210] = 0  # free around the start
    occ[212, 195:205] = 1  # a wall at x ≈ 0.6 m
    plan = np.full((200, 200), 255, dtype=np.uint8)
    return MapUpdate(
        robot_id="hexapod", version=3, seq=99, stamp_s=1.0,
        occupancy=ArrayBlob.from_array(occ, compress=True), occupancy_resolution_m=0.05,
        planning=ArrayBlob.from_array(plan, compress=True), planning_resolution_m=0.1,
    )  # fmt: skip


def test_map_picture_colours_and_orientation() -> None:
    picture = render_map(_map_update())
    x0, y0, x1, y1 = picture.bounds_m
    h, w, _ = picture.image.shape

    def pixel(x: float, y: float) -> tuple[int, ...]:
        col = int((x - x0) / (x1 - x0) * w)
        row = int((y1 - y) / (y1 - y0) * h)
        return tuple(int(v) for v in picture.image[row, col])

    assert pixel(-10 + 212.5 * 0.05, -10 + 200.5 * 0.05) == OCCUPIED_RGBA
    assert pixel(0.0, 0.0) == FREE_RGBA
    assert pixel(x0 + 0.01, y0 + 0.01) == UNKNOWN_RGBA
    raw = png(picture.image)
    assert raw.startswith(b"\x89PNG") and len(zlib.decompress(raw[raw.index(b"IDAT") + 4 : -16]))


def test_map_and_nav_over_rest_and_websocket(client: TestClient, robot) -> None:
    session = robot[2]
    update = _map_update()
    nav = NavStatus(robot_id="hexapod", status="following", goal_xy_m=(1.0, 0.0), seq=5)
    session.put(keys.map_("hexapod"), codec.encode(update))
    session.put(keys.nav("hexapod"), codec.encode(nav))
    wait_for(lambda: client.get("/api/robots/hexapod/map").status_code == 200, 3.0, "map")
    body = client.get("/api/robots/hexapod/map").json()
    assert body["occupancy"]["shape"] == [400, 400] and body["picture"]["png"].startswith("data:")
    wait_for(lambda: client.get("/api/robots/hexapod/nav").status_code == 200, 3.0, "nav")
    assert client.get("/api/robots/hexapod/nav").json()["status"] == "following"
    with client.websocket_connect("/api/robots/hexapod/ws") as ws:
        seen: dict[str, dict] = {}
        while not {"map", "nav"} <= set(seen):
            frame = ws.receive_json()
            seen[frame["type"]] = frame
        assert seen["map"]["image"].startswith("data:image/png;base64,")
        assert seen["nav"]["nav"]["goal_xy_m"] == [1.0, 0.0]


def test_floor_hit_intersects_the_ray_with_z0() -> None:
    assert floor_hit((0.0, 0.0, 2.0), (0.5, 0.0, -1.0)) == pytest.approx((1.0, 0.0))
    assert floor_hit((0.0, 0.0, 2.0), (0.0, 0.0, 1.0)) is None  # looking up
    assert floor_hit((0.0, 0.0, 2.0), (1.0, 0.0, 0.0)) is None  # parallel


def test_explore_start_progress_and_stop(client: TestClient, robot) -> None:
    wrong = client.post("/api/robots/hexapod/explore", json={"bogus": 1})
    assert wrong.status_code == 422 and "bogus" in wrong.text  # refused, not ignored
    assert robot[1].commands == []  # and nothing reached the robot
    started = client.post("/api/robots/hexapod/explore")
    assert started.status_code == 200, started.text
    assert client.post("/api/robots/hexapod/explore", json={}).status_code == 200
    command = robot[1].commands[0]
    assert isinstance(command, GoalCommand) and command.explore and not command.cancel
    # robot-core's refusal (no depth camera) is relayed with its reason
    reason = "this robot has no depth camera, so no map to navigate in"
    robot[1].reply = CommandReply(ok=False, reason=reason)
    refused = client.post("/api/robots/hexapod/explore")
    assert refused.status_code == 422 and refused.json()["detail"] == reason
    robot[1].reply = CommandReply(ok=True)
    # the progress is the nav status's
    nav = NavStatus(
        robot_id="hexapod", status="following", goal_xy_m=(1.2, -0.4), exploring=True,
        explore_detail="to frontier 3 at (1.20, -0.40) m, 5 left", explore_goals=3,
        explore_frontiers=5, known_free_m2=6.5, seq=int(time.time() * 1000),
    )  # fmt: skip
    robot[2].put(keys.nav("hexapod"), codec.encode(nav))
    wait_for(
        lambda: client.get("/api/robots/hexapod/explore").json().get("frontier_goals") == 3,
        3.0,
        "the exploration's progress",
    )
    progress = client.get("/api/robots/hexapod/explore").json()
    assert progress == {
        "robot_id": "hexapod", "active": True, "detail": nav.explore_detail,
        "frontier_goals": 3, "frontiers_left": 5, "known_free_m2": 6.5, "status": "following",
    }  # fmt: skip
    assert client.delete("/api/robots/hexapod/explore").status_code == 200
    assert robot[1].commands[-1].cancel is True
