"""robot-core and the server as separate processes over Zenoh on loopback, driven by REST."""

from __future__ import annotations

import math
import time

import httpx
import pytest

from hexapod.client import Robot
from robot_core import keys
from robot_core.bus.remote import StateSample
from tests.e2e.conftest import Bus
from tests.processes import Stack, wait_for

pytestmark = pytest.mark.processes


def test_rest_only_drive_moves_the_robot(client: Robot) -> None:
    start = client.mode(1)
    assert start is not None and not start.estop
    client.teleop(forward_m_s=0.12, for_s=3.5)
    end = client.state()
    assert start.pose_truth is not None and end.pose_truth is not None
    moved_odom = math.dist(
        (start.pose_odom.x_m, start.pose_odom.y_m), (end.pose_odom.x_m, end.pose_odom.y_m)
    )
    moved_truth = math.dist(
        (start.pose_truth.x_m, start.pose_truth.y_m), (end.pose_truth.x_m, end.pose_truth.y_m)
    )
    assert moved_odom >= 0.2, moved_odom
    assert moved_truth >= 0.2, moved_truth
    assert not end.fallen


def test_deadman_stops_the_robot_when_teleop_stops_arriving(
    stack: Stack, bus: Bus, client: Robot
) -> None:
    samples: list[StateSample] = []
    arrivals: list[float] = []

    def record(robot_id: str, what: str) -> None:
        sample = bus.directory.latest(robot_id)
        if what == "state" and sample is not None:
            samples.append(sample)

    bus.directory.add_listener(record)
    teleop_seen = bus.sniffer.declare_subscriber(
        keys.cmd_teleop(stack.robot_id), lambda _sample: arrivals.append(time.time())
    )
    try:
        ttl_s = 0.5
        run = client.teleop(forward_m_s=0.12, for_s=1.0, ttl_s=ttl_s, stop=False)
        assert run.commands_sent >= 5 and not run.stopped
        wait_for(lambda: samples and samples[-1].state.deadman_tripped, 3.0, "the dead-man to trip")
    finally:
        bus.directory.remove_listener(record)
        teleop_seen.undeclare()
    last_on_bus = arrivals[-1]
    moving = [s for s in samples if s.published_wall_s and s.published_wall_s < last_on_bus]
    assert moving and moving[-1].state.command.forward_m_s > 0.0, "the robot was driving"
    stopped = next(
        s
        for s in samples
        if s.published_wall_s
        and s.published_wall_s > last_on_bus
        and s.state.command.forward_m_s == 0.0
    )
    assert stopped.published_wall_s is not None and stopped.state.deadman_tripped
    period_s = 0.025
    # On robot-core's clock (the sim's, which lags the wall clock on a loaded machine): the
    # last command was applied at the first tick published after it arrived on the bus.
    applied = next(s for s in samples if s.published_wall_s and s.published_wall_s > last_on_bus)
    delay_robot_s = stopped.state.stamp_s - applied.state.stamp_s
    delay_wall_s = stopped.published_wall_s - last_on_bus
    detail = f"stopped {delay_robot_s:.3f} s (robot clock), {delay_wall_s:.3f} s (wall) later"
    assert delay_robot_s <= ttl_s + period_s + 1e-6, detail
    # On the wall clock the sim may run slower than real time when the machine is loaded
    # (measured 0.7× with other jobs running); this bound only catches a dead-man that fails.
    assert delay_wall_s <= 1.0, detail


def test_invalid_requests_never_reach_the_robot(stack: Stack, bus: Bus) -> None:
    arrived: list[str] = []
    subscriber = bus.sniffer.declare_subscriber(
        f"{keys.robot_prefix(stack.robot_id)}/cmd/**", lambda s: arrived.append(str(s.key_expr))
    )
    try:
        wait_for(
            lambda: stack.post("estop/release").status_code == 202 and arrived,
            5.0,
            "a valid command seen",
        )
        arrived.clear()
        cases = [
            ("mode", {"mode": 9}),
            ("mode", {"button": "R9"}),
            ("teleop", {"forward_m_s": 1.0}),
            ("teleop", {"ttl_s": -1}),
        ]
        for path, body in cases:
            response = stack.post(path, body)
            assert response.status_code == 422 and response.json()["detail"], response.text
        bad_json = httpx.post(
            f"{stack.url}/api/robots/{stack.robot_id}/teleop",
            content=b"{nope",
            headers={"content-type": "application/json"},
        )
        assert bad_json.status_code == 422 and "malformed JSON" in bad_json.json()["detail"]
        unknown = httpx.post(f"{stack.url}/api/robots/ghost/estop")
        assert unknown.status_code == 404 and "ghost" in unknown.json()["detail"]
        # Absence cannot be awaited: send one valid command after the invalid ones and check
        # it is the only one that arrived (the bus delivers in order).
        assert stack.post("estop/release").status_code == 202
        wait_for(lambda: arrived, 3.0, "the final valid command")
        assert arrived == [keys.cmd_estop(stack.robot_id)]
    finally:
        subscriber.undeclare()
