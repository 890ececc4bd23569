"""The REST API and WebSocket in-process, against a stand-in robot on a real Zenoh link.

The stand-in is a :class:`RobotNode` whose loop only records commands, so every test can
check what reached the robot (and that invalid requests reached nothing).
"""

from __future__ import annotations

import json
import re
import time
from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError

from hexapod.server.app import ServerSettings, create_app
from hexapod.server.ws_frames import FRAME_OF_TYPE
from robot_core.bus.node import RobotNode
from robot_core.bus.session import Endpoints, open_session
from robot_core.messages import (
    ESTOP_LATCHED_REASON,
    CommandReply,
    EStopCommand,
    ModeCommand,
    Refusal,
    TeleopCommand,
)
from tests.bus.fakes import RecordingSink, make_state
from tests.processes import free_port, wait_for


@dataclass
class Robot:
    node: RobotNode
    sink: RecordingSink


@pytest.fixture(scope="module")
def endpoint() -> str:
    return f"tcp/127.0.0.1:{free_port()}"


@pytest.fixture(scope="module")
def robot(endpoint: str) -> Iterator[Robot]:
    session = open_session(Endpoints(listen=(endpoint,)))
    sink = RecordingSink()
    node = RobotNode(session, "hexapod", sink)
    try:
        yield Robot(node, sink)
    finally:
        node.close()
        session.close()


@pytest.fixture(autouse=True)
def _fresh_sink(robot: Robot) -> None:
    robot.sink.commands.clear()
    robot.sink.arrived.clear()


@pytest.fixture(scope="module")
def client(endpoint: str, robot: Robot) -> Iterator[TestClient]:
    settings = ServerSettings(endpoints=Endpoints(connect=(endpoint,)), viser_port=None)
    with TestClient(create_app(settings)) as test_client:

        def has_state() -> bool:
            robot.node.on_tick(make_state(seq=int(time.time() * 1000)), [])
            return test_client.get("/api/robots/hexapod/state").status_code == 200

        wait_for(has_state, 5.0, "the stand-in robot's state at the API", poll_s=0.05)
        yield test_client


def _quiet(robot: Robot) -> None:
    """Give a wrongly published command time to arrive, then check none did."""
    time.sleep(0.2)  # absence cannot be waited on: a bounded grace period
    assert robot.sink.commands == []


def test_robots_online_and_state(client: TestClient) -> None:
    robots = client.get("/api/robots").json()["robots"]
    assert [r["robot_id"] for r in robots] == ["hexapod"]
    state = client.get("/api/robots/hexapod/state").json()
    assert state["robot_id"] == "hexapod" and len(state["joint_positions_rad"]) == 18


@pytest.mark.parametrize(
    ("body", "mode"), [({"mode": 3}, 3), ({"button": "R1"}, 6), ({"button": "l6"}, 1)]
)
def test_mode_by_number_or_button_is_published(
    client: TestClient, robot: Robot, body: dict, mode: int
) -> None:
    response = client.post("/api/robots/hexapod/mode", json=body)
    assert response.status_code == 202, response.text
    wait_for(lambda: robot.sink.commands, 3.0, "the mode command")
    assert robot.sink.commands == [
        ModeCommand(
            mode=mode, stamp_s=robot.sink.commands[0].stamp_s, seq=robot.sink.commands[0].seq
        )
    ]


def seq_of(command: TeleopCommand | EStopCommand) -> int:
    return command.seq


def test_teleop_and_estop_are_published_with_rising_sequence_numbers(
    client: TestClient, robot: Robot
) -> None:
    assert (
        client.post(
            "/api/robots/hexapod/teleop", json={"forward_m_s": 0.1, "ttl_s": 0.4}
        ).status_code
        == 202
    )
    assert client.post("/api/robots/hexapod/estop").status_code == 202
    assert client.post("/api/robots/hexapod/estop/release").status_code == 202
    wait_for(lambda: len(robot.sink.commands) == 3, 3.0, "three commands")
    # Zenoh orders samples per key, not across keys: pick the commands out by type, then
    # check the order the server gave them (sequence numbers).
    commands = robot.sink.commands
    (teleop,) = [c for c in commands if isinstance(c, TeleopCommand)]
    engage, release = sorted((c for c in commands if isinstance(c, EStopCommand)), key=seq_of)
    assert isinstance(teleop, TeleopCommand) and teleop.forward_m_s == 0.1 and teleop.ttl_s == 0.4
    assert isinstance(engage, EStopCommand) and engage.engaged
    assert isinstance(release, EStopCommand) and not release.engaged
    assert teleop.seq < engage.seq < release.seq


@pytest.mark.parametrize(
    ("path", "body", "status", "message"),
    [
        ("mode", {"mode": 7}, 422, "unknown mode 7"),
        ("mode", {"mode": 0}, 422, "unknown mode 0"),
        ("mode", {"button": "X9"}, 422, "unknown button 'X9'"),
        ("mode", {}, 422, "exactly one of"),
        ("mode", {"mode": 1, "button": "L6"}, 422, "exactly one of"),
        ("mode", {"mode": "walk"}, 422, "mode"),
        ("teleop", {"forward_m_s": 0.5}, 422, "forward_m_s must be within ±0.12"),
        ("teleop", {"sideways_m_s": -1}, 422, "sideways_m_s must be within ±0.08"),
        ("teleop", {"yaw_rate_rad_s": 3}, 422, "yaw_rate_rad_s must be within ±0.6"),
        ("teleop", {"ttl_s": 0}, 422, "ttl_s must be in (0, 2]"),
        ("teleop", {"ttl_s": 10}, 422, "ttl_s must be in (0, 2]"),
        ("teleop", {"forward": 0.1}, 422, "forward: Extra inputs are not permitted"),
        ("teleop", {"forward_m_s": "fast"}, 422, "forward_m_s"),
        ("teleop", {"source": "a b"}, 422, "source must be"),
    ],
)
def test_invalid_input_is_refused_with_a_message_and_nothing_is_published(
    client: TestClient, robot: Robot, path: str, body: dict, status: int, message: str
) -> None:
    response = client.post(f"/api/robots/hexapod/{path}", json=body)
    assert response.status_code == status
    assert message in response.json()["detail"]
    _quiet(robot)


def test_malformed_json_says_so(client: TestClient, robot: Robot) -> None:
    response = client.post(
        "/api/robots/hexapod/teleop",
        content=b'{"forward_m_s": 0.1,',
        headers={"content-type": "application/json"},
    )
    assert response.status_code == 422
    assert "malformed JSON" in response.json()["detail"]
    _quiet(robot)


@pytest.mark.parametrize("robot_id", ["nobody", "bad id!"])
def test_unknown_robot_is_404_for_every_route(
    client: TestClient, robot: Robot, robot_id: str
) -> None:
    for method, path, body in [
        ("get", "state", None),
        ("get", "events", None),
        ("post", "mode", {"mode": 1}),
        ("post", "teleop", {"forward_m_s": 0.1}),
        ("post", "estop", None),
        ("post", "estop/release", None),
    ]:
        response = client.request(method, f"/api/robots/{robot_id}/{path}", json=body)
        assert response.status_code == 404, (path, response.text)
        assert robot_id in response.json()["detail"]
    _quiet(robot)


def test_websocket_streams_state_and_answers_pings(client: TestClient, robot: Robot) -> None:
    with client.websocket_connect("/api/robots/hexapod/ws") as ws:
        assert ws.receive_json() == {"type": "online", "robot_id": "hexapod", "online": True}
        robot.node.on_tick(make_state(seq=10**12, x_m=0.42), [])
        ws.send_json({"type": "ping", "t": 123.5})
        seen: set[str] = set()
        while not {"state", "pong"} <= seen:
            frame = ws.receive_json()
            seen.add(frame["type"])
            if frame["type"] == "pong":
                assert frame["t"] == 123.5
            if frame["type"] == "state":
                assert frame["state"]["robot_id"] == "hexapod"
                assert frame["published_s"] > 0


def test_docs_and_the_page_are_served(client: TestClient) -> None:
    assert client.get("/docs").status_code == 200
    paths = client.get("/openapi.json").json()["paths"]
    assert "/api/robots/{robot_id}/teleop" in paths
    page = client.get("/")
    assert page.status_code == 200 and "E-STOP" in page.text
    assert client.get("/app.js").status_code == 200


def test_websocket_flow_control_caps_unacknowledged_states(
    client: TestClient, robot: Robot
) -> None:
    with client.websocket_connect("/api/robots/hexapod/ws") as ws:
        assert ws.receive_json()["type"] == "online"
        ws.send_json({"type": "ack", "n": 0})
        time.sleep(0.1)  # the ack is read by the server's reader task
        base = 10**12 + 1000
        states = 0
        for i in range(40):
            robot.node.on_tick(make_state(seq=base + i), [])
            time.sleep(0.01)
        ws.send_json({"type": "ping", "t": 1})
        while True:  # everything up to the pong: the states the server let through
            frame = ws.receive_json()
            if frame["type"] == "pong":
                break
            states += frame["type"] == "state"
        assert 1 <= states <= 20, states


def test_mode_refused_while_latched_is_409_with_robot_cores_reason(
    client: TestClient, robot: Robot
) -> None:
    reason = f"mode 5 refused: {ESTOP_LATCHED_REASON}"
    robot.sink.reply = CommandReply(ok=False, reason=reason, refusal=Refusal.ESTOP_LATCHED)
    try:
        response = client.post("/api/robots/hexapod/mode", json={"mode": 5})
        assert response.status_code == 409 and response.json()["detail"] == reason
        # Control: an invalid-command refusal by robot-core stays a 422.
        robot.sink.reply = CommandReply(ok=False, reason="nope", refusal=Refusal.INVALID)
        assert client.post("/api/robots/hexapod/mode", json={"mode": 5}).status_code == 422
    finally:
        robot.sink.reply = CommandReply(ok=True)


def test_teleop_while_the_state_says_latched_is_409(client: TestClient, robot: Robot) -> None:
    body = {"forward_m_s": 0.1, "ttl_s": 0.4}

    def latched(estop: bool) -> int:
        robot.node.on_tick(make_state(seq=int(time.time() * 1e6), estop=estop), [])
        sample = client.app.state.console.directory.latest("hexapod")  # type: ignore[attr-defined]
        return sample is not None and sample.state.estop is estop

    try:
        wait_for(lambda: latched(True), 3.0, "a latched state at the server")
        response = client.post("/api/robots/hexapod/teleop", json=body)
        assert response.status_code == 409
        assert ESTOP_LATCHED_REASON in response.json()["detail"]
        _quiet(robot)
    finally:
        wait_for(lambda: latched(False), 3.0, "a released state at the server")
    assert client.post("/api/robots/hexapod/teleop", json=body).status_code == 202


def test_openapi_declares_errors_and_typed_bodies(client: TestClient) -> None:
    spec = client.get("/openapi.json").json()
    ops = {(m, p): op for p, item in spec["paths"].items() for m, op in item.items()}
    assert {"404", "409", "422", "504"} <= set(
        ops[("post", "/api/robots/{robot_id}/mode")]["responses"]
    )
    assert "409" in ops[("post", "/api/robots/{robot_id}/teleop")]["responses"]
    assert "409" in ops[("post", "/api/robots/{robot_id}/goal")]["responses"]
    assert "503" in ops[("get", "/api/robots/{robot_id}/state")]["responses"]
    for (method, path), op in ops.items():
        ok = op["responses"].get("200") or op["responses"].get("202")
        schema = ok["content"]["application/json"]["schema"]
        assert schema != {}, f"{method} {path} has an empty response schema"
        if "{robot_id}" in path:
            assert op["responses"]["404"]["content"]["application/json"]["schema"] == {
                "$ref": "#/components/schemas/ErrorBody"
            }, path
    schemas = spec["components"]["schemas"]
    assert {"RobotState", "NavStatus", "WsState", "WsMap", "WsPing"} <= set(schemas)
    refs = set(re.findall(r'"#/components/schemas/([^"]+)"', json.dumps(spec)))
    assert refs <= set(schemas), f"dangling schema references: {sorted(refs - set(schemas))}"
    assert "/ws" in spec["info"]["description"] and "WsAck" in spec["info"]["description"]


def test_docs_and_redoc_use_only_packaged_assets(client: TestClient) -> None:
    for page in ("/docs", "/redoc"):
        html = client.get(page).text
        assert "http://" not in html and "https://" not in html, page
        for asset in re.findall(r'(?:src|href)="(/docs-assets/[^"]+)"', html):
            response = client.get(asset)
            assert response.status_code == 200 and len(response.content) > 1000, asset


def test_websocket_frames_match_their_documented_schemas(client: TestClient, robot: Robot) -> None:
    with client.websocket_connect("/api/robots/hexapod/ws") as ws:
        robot.node.on_tick(make_state(seq=10**13), [])
        ws.send_json({"type": "ping", "t": 1.0})
        seen: set[str] = set()
        while not {"online", "state", "pong"} <= seen:
            frame = ws.receive_json()
            FRAME_OF_TYPE[frame["type"]].model_validate(frame)
            seen.add(frame["type"])
    with pytest.raises(ValidationError):  # control: a frame that breaks its schema
        FRAME_OF_TYPE["online"].model_validate({"type": "online", "robot_id": "x"})
