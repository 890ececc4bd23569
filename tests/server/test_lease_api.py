"""The lease over REST, against a stand-in robot on a real Zenoh link (fixtures of test_api)."""

from __future__ import annotations

import time

from fastapi.testclient import TestClient

from robot_core.messages import EStopCommand, GoalCommand, ModeCommand, TeleopCommand
from tests.processes import wait_for
from tests.server import test_api as _api
from tests.server.test_api import Robot

# The stand-in robot and the in-process server of test_api (one per module).
endpoint, robot, client, _fresh_sink = _api.endpoint, _api.robot, _api.client, _api._fresh_sink

LEASE = "/api/robots/hexapod/lease"
DRIVE = {"forward_m_s": 0.05, "ttl_s": 0.4}
MISSION = {"waypoints_xy_m": [[1.0, 0.0], [1.0, 1.0]]}

#: Routes under /api/robots/{robot_id} that change nothing on the robot or are open to all by
#: design (the e-stop always gets through; the lease routes manage the lease itself; a replay
#: plays a recording on the server).
NOT_LEASE_GATED = {
    ("POST", "/api/robots/{robot_id}/estop"),
    ("POST", "/api/robots/{robot_id}/lease"),
    ("POST", "/api/robots/{robot_id}/lease/answer"),
    ("DELETE", "/api/robots/{robot_id}/lease"),
    ("POST", "/api/robots/{robot_id}/replay"),
}


def _register(client: TestClient, name: str) -> dict[str, str]:
    response = client.post("/api/clients", json={"name": name})
    assert response.status_code == 200, response.text
    return {"X-Client-Id": response.json()["client_id"]}


def test_holder_drives_watcher_gets_409_naming_the_holder_and_its_estop_ends_the_lease(
    client: TestClient, robot: Robot
) -> None:
    booth, phone = _register(client, "booth laptop"), _register(client, "phone")
    try:
        taken = client.post(LEASE, headers=booth).json()
        assert taken["outcome"] == "granted" and taken["you_hold"]
        seen = client.get(LEASE, headers=phone).json()
        assert seen["holder_name"] == "booth laptop" and not seen["you_hold"]

        ok = client.post("/api/robots/hexapod/teleop", json=DRIVE, headers=booth)
        assert ok.status_code == 202
        wait_for(lambda: robot.sink.commands, 3.0, "the holder's teleop")
        sent = robot.sink.commands[0]
        assert isinstance(sent, TeleopCommand) and sent.sender == "booth laptop"

        robot.sink.commands.clear()
        for method, path, body in (
            ("POST", "/api/robots/hexapod/teleop", DRIVE),
            ("POST", "/api/robots/hexapod/mode", {"mode": 1}),
            ("POST", "/api/robots/hexapod/goal", {"x_m": 1.0, "y_m": 0.0}),
            ("DELETE", "/api/robots/hexapod/goal", None),
            ("POST", "/api/robots/hexapod/mission", MISSION),
            ("DELETE", "/api/robots/hexapod/mission", None),
            ("POST", "/api/robots/hexapod/sim/boxes", {"x_m": 1.0, "y_m": 0.0}),
            ("DELETE", "/api/robots/hexapod/sim/boxes/box1", None),
            ("POST", "/api/robots/hexapod/reset", None),
        ):
            for headers in (phone, {}):
                refused = client.request(method, path, json=body, headers=headers)
                assert refused.status_code == 409, (method, path, refused.text)
                assert "'booth laptop' has control" in refused.json()["detail"]
        time.sleep(0.2)
        assert robot.sink.commands == []

        # control: the holder's mission and its cancel go through, under the holder's name
        started = client.post("/api/robots/hexapod/mission", json=MISSION, headers=booth)
        assert started.status_code == 200, started.text
        cancelled = client.delete("/api/robots/hexapod/mission", headers=booth)
        assert cancelled.status_code == 200, cancelled.text
        wait_for(lambda: len(robot.sink.commands) >= 2, 3.0, "the holder's mission commands")
        mission, cancel = robot.sink.commands[:2]
        assert isinstance(mission, GoalCommand) and mission.waypoints_xy_m == (
            (1.0, 0.0),
            (1.0, 1.0),
        )
        assert isinstance(cancel, GoalCommand) and cancel.cancel
        assert {mission.sender, cancel.sender} == {"booth laptop"}
        robot.sink.commands.clear()

        # the watcher's e-stop goes through and ends the lease
        assert client.post("/api/robots/hexapod/estop", headers=phone).status_code == 202
        wait_for(lambda: robot.sink.commands, 3.0, "the watcher's e-stop")
        stop = robot.sink.commands[0]
        assert isinstance(stop, EStopCommand) and stop.engaged and stop.sender == "phone"
        assert client.get(LEASE).json()["holder_name"] is None
    finally:
        client.delete(LEASE, headers=booth)


def _command_routes(client: TestClient) -> set[tuple[str, str]]:
    """Every state-changing operation under /api/robots/{robot_id}, from the OpenAPI schema."""
    paths = client.get("/openapi.json").json()["paths"]
    return {
        (method.upper(), path)
        for path, ops in paths.items()
        if path.startswith("/api/robots/{robot_id}")
        for method in ops
        if method in ("post", "put", "patch", "delete")
    }


def test_every_command_route_depends_on_the_lease(client: TestClient, robot: Robot) -> None:
    """A watcher gets 409 naming the holder from every command route the API has (the lease
    dependency runs before the body is validated, so an empty body is enough)."""
    routes = _command_routes(client)
    # the walk finds what it should (an empty walk would pass vacuously)
    assert ("POST", "/api/robots/{robot_id}/mission") in routes
    assert routes >= NOT_LEASE_GATED, NOT_LEASE_GATED - routes  # the allow-list is not stale
    booth, phone = _register(client, "route walker"), _register(client, "phone")
    robot.sink.commands.clear()
    try:
        assert client.post(LEASE, headers=booth).json()["you_hold"]
        ungated = []
        for method, path in sorted(routes - NOT_LEASE_GATED):
            url = path.replace("{robot_id}", "hexapod").replace("{name}", "box1")
            answer = client.request(method, url, json={}, headers=phone)
            if answer.status_code != 409 or "'route walker' has control" not in answer.text:
                ungated.append((method, path, answer.status_code))
        assert ungated == [], f"command routes a watcher can use: {ungated}"
        time.sleep(0.2)
        assert robot.sink.commands == []
    finally:
        client.delete(LEASE, headers=booth)


def test_the_holders_estop_keeps_the_lease_and_release_needs_it(client: TestClient) -> None:
    booth, phone = _register(client, "booth"), _register(client, "watcher")
    try:
        client.post(LEASE, headers=booth)
        assert client.post("/api/robots/hexapod/estop", headers=booth).status_code == 202
        assert client.get(LEASE).json()["holder_name"] == "booth"
        release = "/api/robots/hexapod/estop/release"
        assert client.post(release, headers=phone).status_code == 409
        assert client.post(release, headers=booth).status_code == 202
        assert client.delete(LEASE, headers=phone).status_code == 409
    finally:
        assert client.delete(LEASE, headers=booth).status_code == 200


def test_a_silent_holder_loses_the_lease_and_the_robot_is_stopped(
    client: TestClient, robot: Robot
) -> None:
    booth = _register(client, "leaver")
    client.post(LEASE, headers=booth)
    robot.sink.commands.clear()
    t0 = time.monotonic()
    wait_for(lambda: client.get(LEASE).json()["holder_name"] is None, 4.0, "the lease lost")
    assert time.monotonic() - t0 >= 1.5  # control: not before the 2-s timeout
    wait_for(lambda: len(robot.sink.commands) >= 2, 3.0, "the stop commands")
    kinds = {type(c) for c in robot.sink.commands}
    assert kinds == {TeleopCommand, GoalCommand}
    teleop = next(c for c in robot.sink.commands if isinstance(c, TeleopCommand))
    assert teleop.forward_m_s == 0.0 and teleop.sender == "lease"
    goal = next(c for c in robot.sink.commands if isinstance(c, GoalCommand))
    assert goal.cancel


def test_heartbeat_keeps_the_lease(client: TestClient, robot: Robot) -> None:
    booth = _register(client, "steady")
    try:
        client.post(LEASE, headers=booth)
        for _ in range(6):
            time.sleep(0.5)
            assert client.post("/api/clients/me/heartbeat", headers=booth).status_code == 200
        assert client.get(LEASE).json()["holder_name"] == "steady"
        ok = client.post("/api/robots/hexapod/mode", json={"mode": 1}, headers=booth)
        assert ok.status_code == 202
        wait_for(lambda: robot.sink.commands, 3.0, "the mode command")
        assert robot.sink.commands[-1] == ModeCommand(
            mode=1,
            sender="steady",
            stamp_s=robot.sink.commands[-1].stamp_s,
            seq=robot.sink.commands[-1].seq,
        )
    finally:
        client.delete(LEASE, headers=booth)


def test_unknown_clients_and_bad_names_are_refused(client: TestClient) -> None:
    assert client.post(LEASE, headers={"X-Client-Id": "forged"}).status_code == 404
    assert client.post("/api/clients/me/heartbeat").status_code == 404
    bad = client.post("/api/clients", json={"name": ""})
    assert bad.status_code == 422 and "must not be empty" in bad.json()["detail"]


def test_reset_goes_to_robot_core_and_its_refusal_comes_back(
    client: TestClient, robot: Robot
) -> None:
    from robot_core.messages import CommandReply, Refusal, ResetCommand

    booth = _register(client, "resetter")
    ok = client.post("/api/robots/hexapod/reset", headers=booth)
    assert ok.status_code == 200 and ok.json()["reset"] is True
    wait_for(lambda: robot.sink.commands, 3.0, "the reset command")
    sent = robot.sink.commands[-1]
    assert isinstance(sent, ResetCommand) and sent.sender == "resetter"
    reason = "reset refused: the dynamixel backend is a real robot: nobody can respawn it"
    robot.sink.reply = CommandReply(ok=False, reason=reason, refusal=Refusal.INVALID)
    try:
        refused = client.post("/api/robots/hexapod/reset", headers=booth)
        assert refused.status_code == 422 and refused.json()["detail"] == reason
    finally:
        robot.sink.reply = CommandReply(ok=True)
